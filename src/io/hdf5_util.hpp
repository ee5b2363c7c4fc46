#pragma once
// Thin RAII over the HDF5 C API for the io layer: every handle closes itself, every call is
// checked, and HDF5's own error stack becomes the text of a gf::IoError.
#include <hdf5.h>

#include <string>

namespace gf::io::h5 {

// Silences HDF5's automatic error printing for its lifetime and restores the previous handler.
class ErrorSilencer {
 public:
  ErrorSilencer();
  ~ErrorSilencer();
  ErrorSilencer(const ErrorSilencer&) = delete;
  ErrorSilencer& operator=(const ErrorSilencer&) = delete;

 private:
  H5E_auto2_t old_func_ = nullptr;
  void* old_data_ = nullptr;
};

// The current HDF5 error stack as one line (API call first, then the most specific cause).
std::string error_stack_text();

// Throws gf::IoError "<context> (<path>): <HDF5 error stack>".
[[noreturn]] void fail(const std::string& path, const std::string& context);

// Owns one hid_t; closes it with the function matching its kind.
class Handle {
 public:
  Handle() = default;
  explicit Handle(hid_t id) : id_(id) {}
  ~Handle() { reset(); }
  Handle(Handle&& o) noexcept : id_(o.id_) { o.id_ = H5I_INVALID_HID; }
  Handle& operator=(Handle&& o) noexcept;
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;

  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  // Closes now and reports whether HDF5 succeeded (a file close is where buffered data hits disk).
  bool close();
  void reset() { close(); }

 private:
  hid_t id_ = H5I_INVALID_HID;
};

// Returns a Handle or throws naming the path and what was being done.
inline Handle checked(hid_t id, const std::string& path, const std::string& context) {
  if (id < 0) fail(path, context);
  return Handle(id);
}
inline void check(herr_t status, const std::string& path, const std::string& context) {
  if (status < 0) fail(path, context);
}

}  // namespace gf::io::h5
