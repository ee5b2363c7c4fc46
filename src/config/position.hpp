#pragma once
// Where a parameter's value came from: a place in a case file, a --set override, or the default.
#include <string>

namespace gf::config {

struct Position {
  std::string source;  // file name, "--set #2 (grid.nx=abc)", or "(default)"
  int line = 0;        // 1-based; 0 when the source has no lines (override, default)
  int column = 0;

  static Position in_default() { return Position{"(default)", 0, 0}; }
  bool is_default() const { return source == "(default)" && line == 0; }
  // "case.toml:12:5", or just the source when there is no line.
  std::string str() const;
};

}  // namespace gf::config
