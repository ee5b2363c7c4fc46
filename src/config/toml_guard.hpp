#pragma once
// toml::parse behind a guard for a toml++ 3.3 bug: it reaches __builtin_unreachable (undefined
// behaviour) when it asks whether some non-ASCII characters are whitespace, i.e. U+00A1..U+0499
// (Latin-1, Greek, Cyrillic, ...), U+2D5E..U+3157 or U+FE76..U+FEFE outside strings, in quoted
// keys, or first on a line continued by a backslash (marzer/tomlplusplus#190, #295; found by
// tests/fuzz/fuzz_config). Only internal to src/config: it includes toml++.
#include <string>
#include <string_view>
#include <toml++/toml.h>

namespace gf::config {

// Like toml::parse(text, source): throws toml::parse_error with the position for syntax errors,
// and also for non-ASCII characters anywhere but string values and comments (never valid TOML
// except in quoted keys, which no schema has) before toml++ ever sees them.
toml::table parse_toml_guarded(std::string_view text, const std::string& source);

}  // namespace gf::config
