#include <cmath>
#include <set>
#include <vector>

#include "core/errors.hpp"
#include "io/atomic_file.hpp"
#include "io/hdf5_util.hpp"
#include "io/snapshot.hpp"
#include "io/snapshot_layout.hpp"

namespace gf::io {

namespace {

using h5::check;
using h5::checked;
using h5::Handle;

void require(bool ok, const std::string& path, const std::string& what) {
  if (!ok) throw gf::IoError("cannot write snapshot " + path + ": " + what);
}

void validate(const Snapshot& s, const std::string& path) {
  const GridInfo& g = s.grid;
  require(g.nx > 0 && g.ny > 0 && g.nz > 0, path, "grid dimensions must be positive");
  for (const double h : {g.dx, g.dy, g.dz})
    require(std::isfinite(h) && h > 0, path, "grid spacing must be positive and finite");
  std::set<std::string> names;
  for (const FieldData& f : s.fields) {
    require(!f.name.empty() && f.name.find('/') == std::string::npos && f.name != ".", path,
            "invalid field name '" + f.name + "'");
    require(!layout::is_coordinate_dataset(f.name), path,
            "field name '" + f.name + "' is reserved for coordinates");
    require(names.insert(f.name).second, path, "duplicate field '" + f.name + "'");
    require(f.ncomp >= 1 && f.ncomp <= layout::kVectorWidth, path,
            "field '" + f.name + "' has ncomp " + std::to_string(f.ncomp) + " (must be 1..3)");
    require(f.data.size() == static_cast<size_t>(f.ncomp * g.cells()), path,
            "field '" + f.name + "' has " + std::to_string(f.data.size()) + " values, expected " +
                std::to_string(f.ncomp * g.cells()));
  }
  std::set<std::string> attrs;
  for (const auto& [name, value] : s.attributes) {
    (void)value;
    require(!name.empty() && !layout::is_reserved_attribute(name), path,
            "attribute name '" + name + "' is empty or reserved");
    require(attrs.insert(name).second, path, "duplicate attribute '" + name + "'");
  }
  for (const auto& [name, text] : s.text_attributes) {
    require(!name.empty() && !layout::is_reserved_attribute(name), path,
            "attribute name '" + name + "' is empty or reserved");
    require(attrs.insert(name).second, path, "duplicate attribute '" + name + "'");
    require(text.find('\0') == std::string::npos, path, "text attribute '" + name + "' contains a NUL");
  }
}

void write_attribute(hid_t loc, const std::string& name, hid_t file_type, hid_t mem_type,
                     const void* values, hsize_t count, bool scalar, const std::string& path) {
  const std::string what = "cannot write attribute '" + name + "'";
  Handle space = checked(scalar ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &count, nullptr),
                         path, what);
  Handle attr = checked(H5Acreate2(loc, name.c_str(), file_type, space.get(), H5P_DEFAULT,
                                   H5P_DEFAULT), path, what);
  check(H5Awrite(attr.get(), mem_type, values), path, what);
  if (!attr.close()) h5::fail(path, what);
}

void write_double_attribute(hid_t loc, const std::string& name, double v, const std::string& path) {
  write_attribute(loc, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &v, 1, true, path);
}

void write_text_attribute(hid_t loc, const std::string& name, const std::string& text,
                          const std::string& path) {
  const std::string what = "cannot write attribute '" + name + "'";
  Handle type = checked(H5Tcopy(H5T_C_S1), path, what);
  check(H5Tset_size(type.get(), text.size() + 1), path, what);
  check(H5Tset_strpad(type.get(), H5T_STR_NULLTERM), path, what);
  Handle space = checked(H5Screate(H5S_SCALAR), path, what);
  Handle attr = checked(H5Acreate2(loc, name.c_str(), type.get(), space.get(), H5P_DEFAULT,
                                   H5P_DEFAULT), path, what);
  check(H5Awrite(attr.get(), type.get(), text.c_str()), path, what);
  if (!attr.close()) h5::fail(path, what);
}

void write_dataset(hid_t file, const std::string& name, int rank, const hsize_t* dims,
                   const double* data, const std::string& path) {
  const std::string what = "cannot write dataset '" + name + "'";
  Handle space = checked(H5Screate_simple(rank, dims, nullptr), path, what);
  Handle dset = checked(H5Dcreate2(file, name.c_str(), H5T_IEEE_F64LE, space.get(), H5P_DEFAULT,
                                   H5P_DEFAULT, H5P_DEFAULT), path, what);
  check(H5Dwrite(dset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), path, what);
  if (!dset.close()) h5::fail(path, what);
}

void write_field(hid_t file, const FieldData& f, const GridInfo& g, const std::string& path) {
  const hsize_t nz = g.nz, ny = g.ny, nx = g.nx;
  if (f.ncomp == 1) {
    const hsize_t dims[3] = {nz, ny, nx};
    write_dataset(file, f.name, 3, dims, f.data.data(), path);
    return;
  }
  // (comp, k, j, i) -> (k, j, i, comp) padded with zeros to 3 components.
  const size_t n = static_cast<size_t>(g.cells());
  std::vector<double> padded(layout::kVectorWidth * n, 0.0);
  for (int c = 0; c < f.ncomp; ++c)
    for (size_t cell = 0; cell < n; ++cell)
      padded[layout::kVectorWidth * cell + c] = f.data[c * n + cell];
  const hsize_t dims[4] = {nz, ny, nx, static_cast<hsize_t>(layout::kVectorWidth)};
  write_dataset(file, f.name, 4, dims, padded.data(), path);

  Handle dset = checked(H5Dopen2(file, f.name.c_str(), H5P_DEFAULT), path, "cannot reopen '" + f.name + "'");
  const int ncomp = f.ncomp;
  write_attribute(dset.get(), layout::kNcomp, H5T_STD_I32LE, H5T_NATIVE_INT, &ncomp, 1, true, path);
}

void write_coordinate(hid_t file, const char* name, int n, double lo, double h,
                      const std::string& path) {
  std::vector<double> centres(n);
  for (int i = 0; i < n; ++i) centres[i] = lo + (i + 0.5) * h;
  const hsize_t dims[1] = {static_cast<hsize_t>(n)};
  write_dataset(file, name, 1, dims, centres.data(), path);
}

// The whole file built in memory (HDF5's core driver, no backing store) and returned as bytes, so
// that every disk error happens in our own write (plain errno) and never leaves HDF5 holding a
// half-written file it tries to flush again at exit. Every handle is closed on return or throw.
std::vector<unsigned char> file_image(const std::string& tmp, const Snapshot& s) {
  Handle fapl = checked(H5Pcreate(H5P_FILE_ACCESS), tmp, "cannot create property list");
  check(H5Pset_fapl_core(fapl.get(), 1 << 20, 0), tmp, "cannot select the in-memory driver");
  // Track creation order so read_snapshot returns fields and attributes in the order written.
  Handle fcpl = checked(H5Pcreate(H5P_FILE_CREATE), tmp, "cannot create property list");
  const unsigned order = H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED;
  check(H5Pset_link_creation_order(fcpl.get(), order), tmp, "cannot set link order");
  check(H5Pset_attr_creation_order(fcpl.get(), order), tmp, "cannot set attribute order");
  Handle file = checked(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, fcpl.get(), fapl.get()), tmp,
                        "cannot create HDF5 file");
  const hid_t f = file.get();
  const GridInfo& g = s.grid;

  write_double_attribute(f, layout::kTime, s.time, tmp);
  const long long step = s.step;
  write_attribute(f, layout::kStep, H5T_STD_I64LE, H5T_NATIVE_LLONG, &step, 1, true, tmp);
  const double origin[3] = {g.x0, g.y0, g.z0};
  const double spacing[3] = {g.dx, g.dy, g.dz};
  const long long dims[3] = {g.nx, g.ny, g.nz};
  write_attribute(f, layout::kOrigin, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, origin, 3, false, tmp);
  write_attribute(f, layout::kSpacing, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, spacing, 3, false, tmp);
  write_attribute(f, layout::kDims, H5T_STD_I64LE, H5T_NATIVE_LLONG, dims, 3, false, tmp);
  for (const auto& [name, value] : s.attributes) write_double_attribute(f, name, value, tmp);
  for (const auto& [name, text] : s.text_attributes) write_text_attribute(f, name, text, tmp);

  write_coordinate(f, "x", g.nx, g.x0, g.dx, tmp);
  write_coordinate(f, "y", g.ny, g.y0, g.dy, tmp);
  write_coordinate(f, "z", g.nz, g.z0, g.dz, tmp);
  for (const FieldData& field : s.fields) write_field(f, field, g, tmp);

  check(H5Fflush(f, H5F_SCOPE_GLOBAL), tmp, "cannot flush HDF5 file");
  const ssize_t size = H5Fget_file_image(f, nullptr, 0);
  if (size <= 0) h5::fail(tmp, "cannot size the HDF5 file image");
  std::vector<unsigned char> image(static_cast<size_t>(size));
  if (H5Fget_file_image(f, image.data(), image.size()) != size) h5::fail(tmp, "cannot copy the HDF5 file image");
  if (!file.close()) h5::fail(tmp, "cannot close HDF5 file");
  return image;
}

}  // namespace

void write_snapshot(const std::string& path, const Snapshot& snapshot) {
  validate(snapshot, path);
  h5::ErrorSilencer quiet;
  std::vector<unsigned char> image;
  try {
    image = file_image(tmp_path_for(path), snapshot);
  } catch (const gf::IoError& e) {
    throw gf::IoError(std::string(e.what()) + " [writing " + path + "]");
  }
  write_bytes_atomic(path, image.data(), image.size());  // tmp + fsync + rename
}

}  // namespace gf::io
