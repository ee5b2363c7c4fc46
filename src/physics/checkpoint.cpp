#include "physics/checkpoint.hpp"

#include "core/errors.hpp"
#include "io/text_format.hpp"

namespace gf {

namespace {

constexpr const char* kFormat = "checkpoint_format";
constexpr double kFormatVersion = 1;
constexpr const char* kCaseToml = "case_toml";
const std::string kMemoryPrefix = "memory_";

bool is_memory(const std::string& name) { return name.compare(0, kMemoryPrefix.size(), kMemoryPrefix) == 0; }

// The loop state as named double attributes (integers up to 2^53 are exact in a double).
std::vector<std::pair<std::string, double>> loop_attributes(const LoopState& l) {
  return {{kFormat, kFormatVersion},
          {"loop_next_output", l.next_output},
          {"loop_next_checkpoint", l.next_checkpoint},
          {"loop_snapshot_index", double(l.snapshot_index)},
          {"loop_last_written_step", double(l.last_written_step)},
          {"loop_last_dt", l.last_dt},
          {"loop_initial_total_mass", l.initial.total_mass},
          {"loop_initial_total_small", l.initial.total_small},
          {"loop_initial_kinetic_energy", l.initial.kinetic_energy},
          {"loop_initial_max_T", l.initial.max_T}};
}

double attribute(const io::Snapshot& s, const std::string& name, const std::string& path) {
  for (const auto& [n, v] : s.attributes)
    if (n == name) return v;
  throw IoError(path + " is not a granflow checkpoint: attribute '" + name + "' missing");
}

// Which grid quantities differ between the case (a) and the checkpoint (b), by their case keys.
std::string grid_differences(const io::GridInfo& a, const io::GridInfo& b) {
  std::string d;
  auto differ = [&](bool same, const std::string& what, const std::string& va, const std::string& vb) {
    if (!same) d += (d.empty() ? "" : "; ") + what + " is " + va + " in the case but " + vb + " in the checkpoint";
  };
  differ(a.nx == b.nx, "grid.nx", std::to_string(a.nx), std::to_string(b.nx));
  differ(a.ny == b.ny, "grid.ny", std::to_string(a.ny), std::to_string(b.ny));
  differ(a.nz == b.nz, "nz", std::to_string(a.nz), std::to_string(b.nz));
  auto pair = [](double u, double v) { return io::format_double(u) + ", " + io::format_double(v); };
  differ(a.x0 == b.x0 && a.y0 == b.y0 && a.z0 == b.z0, "the origin (grid.x0, grid.y0)", pair(a.x0, a.y0),
         pair(b.x0, b.y0));
  differ(a.dx == b.dx && a.dy == b.dy && a.dz == b.dz, "the spacing (grid.lx / grid.nx, grid.ly / grid.ny)",
         pair(a.dx, a.dy), pair(b.dx, b.dy));
  return d;
}

}  // namespace

std::string checkpoint_path(const std::string& dir, const std::string& case_name) {
  return (dir.empty() ? std::string() : dir + "/") + case_name + "_checkpoint.h5";
}

void write_checkpoint(const std::string& path, const Scene& scene, const LoopState& loop,
                      const std::string& case_toml) {
  const State& st = scene.state();
  io::Snapshot s;
  s.grid = grid_info(st.grid);
  s.time = st.time;
  s.step = st.step;
  for (const FieldDesc& f : st.layout.fields()) {
    io::FieldData d{f.name, f.ncomp, {}};
    for (int c = 0; c < f.ncomp; ++c) {
      const std::vector<double> comp = interior_to_host(st.grid, st.U, f.first + c);
      d.data.insert(d.data.end(), comp.begin(), comp.end());
    }
    s.fields.push_back(std::move(d));
  }
  s.attributes = loop_attributes(loop);
  SolverMemory memory = scene.solver_memory();
  for (io::FieldData& f : memory.fields) {
    f.name = kMemoryPrefix + f.name;
    s.fields.push_back(std::move(f));
  }
  for (const auto& [name, value] : memory.numbers) s.attributes.emplace_back(kMemoryPrefix + name, value);
  s.text_attributes = {{kCaseToml, case_toml}};
  io::write_snapshot(path, s);
}

Checkpoint read_checkpoint(const std::string& path) {
  io::Snapshot s = io::read_snapshot(path);
  if (attribute(s, kFormat, path) != kFormatVersion)
    throw IoError(path + ": unsupported checkpoint format " + std::to_string(attribute(s, kFormat, path)));
  Checkpoint c;
  c.grid = s.grid;
  c.time = s.time;
  c.step = s.step;
  LoopState& l = c.loop;
  l.next_output = attribute(s, "loop_next_output", path);
  l.next_checkpoint = attribute(s, "loop_next_checkpoint", path);
  l.snapshot_index = int(attribute(s, "loop_snapshot_index", path));
  l.last_written_step = static_cast<long long>(attribute(s, "loop_last_written_step", path));
  l.last_dt = attribute(s, "loop_last_dt", path);
  l.initial.total_mass = attribute(s, "loop_initial_total_mass", path);
  l.initial.total_small = attribute(s, "loop_initial_total_small", path);
  l.initial.kinetic_energy = attribute(s, "loop_initial_kinetic_energy", path);
  l.initial.max_T = attribute(s, "loop_initial_max_T", path);
  bool found = false;
  for (auto& [name, text] : s.text_attributes)
    if (name == kCaseToml) {
      c.case_toml = std::move(text);
      found = true;
    }
  if (!found) throw IoError(path + " is not a granflow checkpoint: text attribute 'case_toml' missing");
  for (io::FieldData& f : s.fields) {
    if (is_memory(f.name)) {
      f.name.erase(0, kMemoryPrefix.size());
      c.memory.fields.push_back(std::move(f));
    } else {
      c.conserved.push_back(std::move(f));
    }
  }
  for (const auto& [name, value] : s.attributes)
    if (is_memory(name)) c.memory.numbers.emplace_back(name.substr(kMemoryPrefix.size()), value);
  return c;
}

void restore_checkpoint(Scene& scene, const Checkpoint& c, const std::string& source) {
  State& st = scene.state();
  const io::GridInfo g = grid_info(st.grid);
  const std::string diff = grid_differences(g, c.grid);
  if (!diff.empty()) throw InputError(source + ": the grid must not change on restart: " + diff);
  const auto& fields = st.layout.fields();
  bool same_fields = fields.size() == c.conserved.size();
  for (size_t n = 0; same_fields && n < fields.size(); ++n)
    same_fields = fields[n].name == c.conserved[n].name && fields[n].ncomp == c.conserved[n].ncomp;
  if (!same_fields)
    throw InputError(source + ": the checkpoint's conserved fields differ from this scene's (another scene or "
                     "feature set?)");
  const size_t cells = size_t(st.grid.cells());
  for (size_t n = 0; n < fields.size(); ++n)
    for (int comp = 0; comp < fields[n].ncomp; ++comp) {
      const auto first = c.conserved[n].data.begin() + comp * cells;
      host_to_interior(st.grid, std::vector<double>(first, first + cells), st.U, fields[n].first + comp);
    }
  st.time = c.time;
  st.step = c.step;
  scene.refresh_ghosts();
  scene.restore_solver_memory(c.memory);
}

}  // namespace gf
