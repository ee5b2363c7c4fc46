#include "io/hdf5_util.hpp"

#include <vector>

#include "core/errors.hpp"

namespace gf::io::h5 {

ErrorSilencer::ErrorSilencer() {
  H5Eget_auto2(H5E_DEFAULT, &old_func_, &old_data_);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

ErrorSilencer::~ErrorSilencer() { H5Eset_auto2(H5E_DEFAULT, old_func_, old_data_); }

namespace {
herr_t collect_error(unsigned, const H5E_error2_t* err, void* out) {
  auto* lines = static_cast<std::vector<std::string>*>(out);
  std::string line = err->func_name ? err->func_name : "?";
  if (err->desc && err->desc[0]) line += std::string(": ") + err->desc;
  lines->push_back(line);
  return 0;
}
}  // namespace

std::string error_stack_text() {
  std::vector<std::string> lines;  // walked from the API call down to the innermost cause
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_DOWNWARD, collect_error, &lines);
  H5Eclear2(H5E_DEFAULT);
  if (lines.empty()) return "unknown HDF5 error";
  // The API entry and the deepest cause say what failed and why; the middle is HDF5 internals.
  std::string text = lines.front();
  if (lines.size() > 1) text += " <- " + lines.back();
  return text;
}

void fail(const std::string& path, const std::string& context) {
  throw gf::IoError(context + " (" + path + "): " + error_stack_text());
}

Handle& Handle::operator=(Handle&& o) noexcept {
  if (this != &o) {
    reset();
    id_ = o.id_;
    o.id_ = H5I_INVALID_HID;
  }
  return *this;
}

bool Handle::close() {
  if (id_ < 0) return true;
  herr_t status = -1;
  switch (H5Iget_type(id_)) {
    case H5I_FILE: status = H5Fclose(id_); break;
    case H5I_GROUP: status = H5Gclose(id_); break;
    case H5I_DATASET: status = H5Dclose(id_); break;
    case H5I_DATASPACE: status = H5Sclose(id_); break;
    case H5I_DATATYPE: status = H5Tclose(id_); break;
    case H5I_ATTR: status = H5Aclose(id_); break;
    case H5I_GENPROP_LST: status = H5Pclose(id_); break;
    default: status = H5Idec_ref(id_); break;
  }
  id_ = H5I_INVALID_HID;
  return status >= 0;
}

}  // namespace gf::io::h5
