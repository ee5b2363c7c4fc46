// The momentum solve's preconditioner: scalar multigrid blocks per velocity component (side by
// side on one grid where they can be), balanced on the drum's rigid rotation where it is free.
#include "physics/flow/flow_viscous.hpp"
#include "physics/flow/viscous_force.hpp"
#include "solvers/vector_ops.hpp"

namespace gf {

using namespace flow;
using viscous_detail::PreconditionerFaces;

namespace {

// The two velocity components of v (interior) side by side in a 2 nx wide scalar field, and back.
void stack_fields(const Grid& g, const Array4& v, const Array3& s) {
  const Box b{0, g.nk(), g.ng, g.ng + g.ny, g.ng, g.ng + 2 * g.nx};
  par_for("visc_stack", b, KOKKOS_LAMBDA(const int k, const int j, const int is) {
    const int c = is - g.ng >= g.nx ? 1 : 0;
    s(k, j, is) = v(c, k, j, is - c * g.nx);
  });
}

void unstack_fields(const Grid& g, const Array3& s, const Array4& v) {
  const Box b{0, g.nk(), g.ng, g.ng + g.ny, g.ng, g.ng + 2 * g.nx};
  par_for("visc_unstack", b, KOKKOS_LAMBDA(const int k, const int j, const int is) {
    const int c = is - g.ng >= g.nx ? 1 : 0;
    v(c, k, j, is - c * g.nx) = s(k, j, is);
  });
}

}  // namespace

void FlowViscousSolver::stack_preconditioner_blocks() const {
  const Grid g = setup_.grid;
  const CellStencil s0 = prec_op_[0].stencil(), s1 = prec_op_[1].stencil();
  const Array3 a = stacked_op_.a, wx = stacked_op_.wx, wy = stacked_op_.wy;
  // Cell (j, i) of block c sits at (j, i + c nx); face columns likewise, the seam face (block 1's
  // first) carries no coupling; the top y faces are the last row of the box.
  const Box box{0, g.nk(), g.ng, g.ng + g.ny + 1, g.ng, g.ng + 2 * g.nx + 1};
  par_for("visc_prec_stack", box, KOKKOS_LAMBDA(const int k, const int j, const int is) {
    const int c = is - g.ng >= g.nx ? 1 : 0;
    const int i = is - c * g.nx;
    const CellStencil& sc = c == 0 ? s0 : s1;
    const bool cell_row = j < g.ng + g.ny, cell_col = is < g.ng + 2 * g.nx;
    if (cell_row) wx(k, j, is) = (c == 1 && i == g.ng) ? Real(0) : sc.wx(k, j, i);
    if (!cell_col) return;
    wy(k, j, is) = sc.wy(k, j, i);
    if (cell_row) a(k, j, is) = sc.a(k, j, i);
  });
}

void FlowViscousSolver::set_preconditioner_coefficients() {
  const Grid g = setup_.grid;
  const Array3 eta = eta_, m = mass_;
  // Preconditioner blocks: scalar Laplacian-like operators, normal direction weighted 2 eta in the
  // symmetric form; a no-slip (or, for the normal component, any) wall is a Dirichlet term in a.
  const bool sym = setup_.stress == ViscousStress::Symmetric;
  for (int c = 0; c < 2; ++c) {
    CellOperator& op = prec_op_[c];
    const Array3 a = op.a, wx = op.wx, wy = op.wy, aw = op.a_wall;
    const Real fxn = (sym && c == 0) ? 2 : 1, fyn = (sym && c == 1) ? 2 : 1;
    bool dir_lo[2], dir_hi[2];
    for (int d = 0; d < 2; ++d) {
      dir_lo[d] = setup_.bc.lo[d] == BoundaryKind::Wall && (c == d || setup_.wall_slip[d][0] == WallSlip::NoSlip);
      dir_hi[d] = setup_.bc.hi[d] == BoundaryKind::Wall && (c == d || setup_.wall_slip[d][1] == WallSlip::NoSlip);
    }
    const bool dxl = dir_lo[0], dxh = dir_hi[0], dyl = dir_lo[1], dyh = dir_hi[1];
    const bool drum = setup_.drum;
    const EBGeometry eb = eb_;
    const Array3 ww = wall_w_, wwt = wall_wt_;
    const bool coulomb = setup_.wall_coulomb;
    PreconditionerFaces pf;
    pf.eta = eta;
    pf.g = g;
    pf.drum = drum;
    if (drum) {
      pf.kappa = eb_.kappa;
      pf.ax = eb_.ax;
      pf.ay = eb_.ay;
    }
    pf.node_x = sym && c == 1;
    pf.node_y = sym && c == 0;
    pf.fxn = fxn;
    pf.fyn = fyn;
    par_for("visc_prec_coefficients", g.interior(), KOKKOS_LAMBDA(const int k, const int j, const int i) {
      if (drum) {
        wx(k, j, i) = pf.x(k, j, i);
        wy(k, j, i) = pf.y(k, j, i);
        wx(k, j, i + 1) = pf.x(k, j, i + 1);
        wy(k, j + 1, i) = pf.y(k, j + 1, i);
        // Wall friction on this component: normal part n_c^2 w, tangential part (1 - n_c^2) w_t.
        const Real nc = c == 0 ? eb.wnx(k, j, i) : eb.wny(k, j, i);
        const Real wall = coulomb ? ww(k, j, i) * nc * nc + wwt(k, j, i) * (1 - nc * nc) : ww(k, j, i);
        a(k, j, i) = m(k, j, i) + wall;
        if (aw.extent(0) > 0) aw(k, j, i) = wall;
        return;
      }
      wx(k, j, i) = pf.x(k, j, i);
      wy(k, j, i) = pf.y(k, j, i);
      if (i == g.ng + g.nx - 1) wx(k, j, i + 1) = pf.x(k, j, i + 1);
      if (j == g.ng + g.ny - 1) wy(k, j + 1, i) = pf.y(k, j + 1, i);
      Real wall = 0;
      if (i == g.ng && dxl) wall += 2 * fxn * eta(k, j, i) * g.dy / g.dx;
      if (i == g.ng + g.nx - 1 && dxh) wall += 2 * fxn * eta(k, j, i) * g.dy / g.dx;
      if (j == g.ng && dyl) wall += 2 * fyn * eta(k, j, i) * g.dx / g.dy;
      if (j == g.ng + g.ny - 1 && dyh) wall += 2 * fyn * eta(k, j, i) * g.dx / g.dy;
      a(k, j, i) = m(k, j, i) + wall;
      if (aw.extent(0) > 0) aw(k, j, i) = wall;
    });
  }
  if (stacked_) stack_preconditioner_blocks();
}

// Rigid rotation about the drum axis at unit rate in the uncovered cells, 0 in covered ones (their
// identity rows).
void FlowViscousSolver::fill_rotation_mode() const {
  const Grid g = setup_.grid;
  const Array3 kap = eb_.kappa;
  const CircleWall wall = setup_.drum_wall;
  const Array4 z = rot_z_;
  par_for("visc_rotation_mode", g.all(), KOKKOS_LAMBDA(const int k, const int j, const int i) {
    const bool open = kap(k, j, i) > 0;
    z(0, k, j, i) = open ? -(g.yc(j) - wall.yc) : Real(0);
    z(1, k, j, i) = open ? g.xc(i) - wall.xc : Real(0);
  });
}

void FlowViscousSolver::precondition(const Array4& r, const Array4& z) const {
  const bool stacked = stacked_ && stacked_enabled_;
  if (!prec_ready_) {  // set up only when CG iterates: a state at rest needs no preconditioner
    if (stacked) {
      stacked_mg_.setup(stacked_op_);
    } else {
      prec_mg_[0].setup(prec_op_[0]);
      prec_mg_[1].setup(prec_op_[1]);
    }
    prec_ready_ = true;
  }
  if (!stacked) {
    prec_mg_[0].vcycle(component(r, 0), component(z, 0));
    prec_mg_[1].vcycle(component(r, 1), component(z, 1));
    return;
  }
  const Grid g = setup_.grid;
  stack_fields(g, r, stacked_r_);
  stacked_mg_.vcycle(stacked_r_, stacked_z_);
  unstack_fields(g, stacked_z_, z);
}

void FlowViscousSolver::set_rotation_mode() {
  if (!rotation_mode_used()) return;
  apply_momentum(rot_z_, rot_az_, true);
  rot_mode_.set(setup_.grid.interior(), rot_z_, rot_az_);
}

}  // namespace gf
