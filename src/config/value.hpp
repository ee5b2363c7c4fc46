#pragma once
// Typed parameter values and their TOML spelling (shared by validation messages and to_toml).
#include <string>
#include <variant>
#include <vector>

namespace gf::config {

// Order matches the alternatives of Value.
enum class Type { Bool, Int, Real, String, RealList };

using Value = std::variant<bool, int, double, std::string, std::vector<double>>;

inline Type type_of(const Value& v) { return static_cast<Type>(v.index()); }

// TOML literal for a value: reals in the shortest form that reads back bit-identical and always
// look like floats ("2.0"), strings quoted and escaped.
std::string format_real(double x);
std::string quote_string(const std::string& s);
std::string format_value(const Value& v);

}  // namespace gf::config
