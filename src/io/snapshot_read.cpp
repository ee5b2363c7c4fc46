#include <algorithm>
#include <cstring>
#include <optional>

#include "core/errors.hpp"
#include "io/hdf5_util.hpp"
#include "io/snapshot.hpp"
#include "io/snapshot_layout.hpp"

namespace gf::io {

namespace {

using h5::check;
using h5::checked;
using h5::Handle;

[[noreturn]] void bad_layout(const std::string& path, const std::string& what) {
  throw gf::IoError("snapshot " + path + " does not follow the granflow layout: " + what);
}

// Reads a numeric attribute (any integer or float type) as `count` doubles.
std::vector<double> read_attribute(hid_t loc, const std::string& name, const std::string& path) {
  const std::string what = "cannot read attribute '" + name + "'";
  Handle attr = checked(H5Aopen(loc, name.c_str(), H5P_DEFAULT), path, what);
  Handle space = checked(H5Aget_space(attr.get()), path, what);
  const hssize_t count = H5Sget_simple_extent_npoints(space.get());
  if (count < 0) h5::fail(path, what);
  std::vector<double> values(static_cast<size_t>(count));
  check(H5Aread(attr.get(), H5T_NATIVE_DOUBLE, values.data()), path, what);
  return values;
}

double read_scalar_attribute(hid_t loc, const std::string& name, const std::string& path) {
  const std::vector<double> v = read_attribute(loc, name, path);
  if (v.size() != 1) bad_layout(path, "attribute '" + name + "' is not a scalar");
  return v[0];
}

long long read_int64_attribute(hid_t loc, const std::string& name, const std::string& path) {
  const std::string what = "cannot read attribute '" + name + "'";
  Handle attr = checked(H5Aopen(loc, name.c_str(), H5P_DEFAULT), path, what);
  long long v = 0;
  check(H5Aread(attr.get(), H5T_NATIVE_LLONG, &v), path, what);
  return v;
}

// A text attribute's value, or nothing when the attribute is not a string.
std::optional<std::string> read_text_attribute(hid_t loc, const std::string& name, const std::string& path) {
  const std::string what = "cannot read attribute '" + name + "'";
  Handle attr = checked(H5Aopen(loc, name.c_str(), H5P_DEFAULT), path, what);
  Handle type = checked(H5Aget_type(attr.get()), path, what);
  const H5T_class_t cls = H5Tget_class(type.get());
  if (cls == H5T_NO_CLASS) h5::fail(path, what);
  if (cls != H5T_STRING) return std::nullopt;
  const htri_t variable = H5Tis_variable_str(type.get());
  if (variable < 0) h5::fail(path, what);
  if (variable > 0) bad_layout(path, "attribute '" + name + "' is a variable-length string");
  const size_t size = H5Tget_size(type.get());
  if (size == 0) h5::fail(path, what);
  std::string text(size, '\0');
  check(H5Aread(attr.get(), type.get(), text.data()), path, what);
  text.resize(std::strlen(text.c_str()));  // drop the terminator and any padding
  return text;
}

struct OrderIndexes {
  H5_index_t links = H5_INDEX_NAME;
  H5_index_t attributes = H5_INDEX_NAME;
};

// Creation order when the file tracks it (ours do), else names (files written by other tools).
OrderIndexes order_indexes(hid_t file, const std::string& path) {
  // The root group's own creation list has the flags; the file's (H5Fget_create_plist) does not.
  Handle root = checked(H5Gopen2(file, "/", H5P_DEFAULT), path, "cannot open root group");
  Handle gcpl = checked(H5Gget_create_plist(root.get()), path, "cannot read root properties");
  unsigned link_flags = 0, attr_flags = 0;
  check(H5Pget_link_creation_order(gcpl.get(), &link_flags), path, "cannot read link order");
  check(H5Pget_attr_creation_order(gcpl.get(), &attr_flags), path, "cannot read attribute order");
  OrderIndexes idx;
  if (link_flags & H5P_CRT_ORDER_INDEXED) idx.links = H5_INDEX_CRT_ORDER;
  if (attr_flags & H5P_CRT_ORDER_INDEXED) idx.attributes = H5_INDEX_CRT_ORDER;
  return idx;
}

herr_t collect_name(hid_t, const char* name, const H5A_info_t*, void* out) {
  static_cast<std::vector<std::string>*>(out)->push_back(name);
  return 0;
}

std::vector<std::string> attribute_names(hid_t loc, H5_index_t index, const std::string& path) {
  std::vector<std::string> names;
  check(H5Aiterate2(loc, index, H5_ITER_INC, nullptr, collect_name, &names), path,
        "cannot list attributes");
  return names;
}

std::vector<std::string> link_names(hid_t group, H5_index_t index, const std::string& path) {
  H5G_info_t info;
  check(H5Gget_info(group, &info), path, "cannot list datasets");
  std::vector<std::string> names;
  for (hsize_t n = 0; n < info.nlinks; ++n) {
    const ssize_t len =
        H5Lget_name_by_idx(group, ".", index, H5_ITER_INC, n, nullptr, 0, H5P_DEFAULT);
    if (len < 0) h5::fail(path, "cannot list datasets");
    std::string name(static_cast<size_t>(len) + 1, '\0');
    if (H5Lget_name_by_idx(group, ".", index, H5_ITER_INC, n, name.data(), name.size(),
                           H5P_DEFAULT) < 0)
      h5::fail(path, "cannot list datasets");
    name.resize(static_cast<size_t>(len));
    names.push_back(name);
  }
  return names;
}

FieldData read_field(hid_t dset, const std::string& name, const GridInfo& g,
                     const std::string& path, bool with_data) {
  const std::string what = "cannot read dataset '" + name + "'";
  Handle space = checked(H5Dget_space(dset), path, what);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0) h5::fail(path, what);
  if (rank != 3 && rank != 4) bad_layout(path, "dataset '" + name + "' has rank " + std::to_string(rank));
  hsize_t dims[4] = {0, 0, 0, 0};
  if (H5Sget_simple_extent_dims(space.get(), dims, nullptr) < 0) h5::fail(path, what);
  const bool grid_shape = dims[0] == hsize_t(g.nz) && dims[1] == hsize_t(g.ny) && dims[2] == hsize_t(g.nx);
  if (!grid_shape || (rank == 4 && dims[3] != hsize_t(layout::kVectorWidth)))
    bad_layout(path, "dataset '" + name + "' does not have the grid's shape");

  FieldData f;
  f.name = name;
  const size_t n = static_cast<size_t>(g.cells());
  if (rank == 3) {
    if (!with_data) return f;
    f.data.resize(n);
    check(H5Dread(dset, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, f.data.data()), path, what);
    return f;
  }
  f.ncomp = layout::kVectorWidth;
  const htri_t has_ncomp = H5Aexists(dset, layout::kNcomp);
  if (has_ncomp < 0) h5::fail(path, what);
  if (has_ncomp > 0) f.ncomp = static_cast<int>(read_scalar_attribute(dset, layout::kNcomp, path));
  if (f.ncomp < 1 || f.ncomp > layout::kVectorWidth)
    bad_layout(path, "dataset '" + name + "' has ncomp " + std::to_string(f.ncomp));
  if (!with_data) return f;
  std::vector<double> padded(layout::kVectorWidth * n);
  check(H5Dread(dset, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, padded.data()), path, what);
  // (k, j, i, comp) -> (comp, k, j, i), dropping the zero padding.
  f.data.resize(f.ncomp * n);
  for (int c = 0; c < f.ncomp; ++c)
    for (size_t cell = 0; cell < n; ++cell) f.data[c * n + cell] = padded[layout::kVectorWidth * cell + c];
  return f;
}

GridInfo read_grid(hid_t file, const std::string& path) {
  const std::vector<double> origin = read_attribute(file, layout::kOrigin, path);
  const std::vector<double> spacing = read_attribute(file, layout::kSpacing, path);
  const std::vector<double> dims = read_attribute(file, layout::kDims, path);
  if (origin.size() != 3 || spacing.size() != 3 || dims.size() != 3)
    bad_layout(path, "origin, spacing and dims must have 3 entries");
  GridInfo g;
  g.nx = static_cast<int>(dims[0]);
  g.ny = static_cast<int>(dims[1]);
  g.nz = static_cast<int>(dims[2]);
  g.x0 = origin[0], g.y0 = origin[1], g.z0 = origin[2];
  g.dx = spacing[0], g.dy = spacing[1], g.dz = spacing[2];
  if (g.nx <= 0 || g.ny <= 0 || g.nz <= 0) bad_layout(path, "dims must be positive");
  return g;
}

}  // namespace

const FieldData* Snapshot::find(const std::string& name) const {
  const auto it = std::find_if(fields.begin(), fields.end(),
                               [&](const FieldData& f) { return f.name == name; });
  return it == fields.end() ? nullptr : &*it;
}

namespace {

Snapshot read_file(const std::string& path, bool with_data) {
  h5::ErrorSilencer quiet;
  Handle file = checked(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), path,
                        "cannot open HDF5 file");
  const hid_t f = file.get();
  const OrderIndexes order = order_indexes(f, path);

  Snapshot s;
  s.grid = read_grid(f, path);
  s.time = read_scalar_attribute(f, layout::kTime, path);
  s.step = read_int64_attribute(f, layout::kStep, path);
  for (const std::string& name : attribute_names(f, order.attributes, path)) {
    if (layout::is_reserved_attribute(name)) continue;
    if (auto text = read_text_attribute(f, name, path))
      s.text_attributes.emplace_back(name, std::move(*text));
    else
      s.attributes.emplace_back(name, read_scalar_attribute(f, name, path));
  }
  for (const std::string& name : link_names(f, order.links, path)) {
    if (layout::is_coordinate_dataset(name)) continue;
    Handle obj = checked(H5Oopen(f, name.c_str(), H5P_DEFAULT), path, "cannot open '" + name + "'");
    if (H5Iget_type(obj.get()) != H5I_DATASET) continue;  // groups added by other tools
    s.fields.push_back(read_field(obj.get(), name, s.grid, path, with_data));
  }
  return s;
}

}  // namespace

Snapshot read_snapshot(const std::string& path) { return read_file(path, true); }

Snapshot read_snapshot_metadata(const std::string& path) { return read_file(path, false); }

}  // namespace gf::io
