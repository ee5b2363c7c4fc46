#pragma once
// Names fixed by the snapshot HDF5 layout (see snapshot.hpp), shared by writer and reader.
#include <string>

namespace gf::io::layout {

inline constexpr const char* kTime = "time";
inline constexpr const char* kStep = "step";
inline constexpr const char* kOrigin = "origin";
inline constexpr const char* kSpacing = "spacing";
inline constexpr const char* kDims = "dims";
inline constexpr const char* kNcomp = "ncomp";  // per-dataset attribute of vector fields
inline constexpr int kVectorWidth = 3;          // vectors are stored padded to 3 components

inline bool is_reserved_attribute(const std::string& name) {
  return name == kTime || name == kStep || name == kOrigin || name == kSpacing || name == kDims;
}
inline bool is_coordinate_dataset(const std::string& name) {
  return name == "x" || name == "y" || name == "z";
}

}  // namespace gf::io::layout
