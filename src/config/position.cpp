#include "config/position.hpp"

namespace gf::config {

std::string Position::str() const {
  if (line <= 0) return source;
  return source + ":" + std::to_string(line) + ":" + std::to_string(column);
}

}  // namespace gf::config
