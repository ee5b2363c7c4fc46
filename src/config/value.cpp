#include "config/value.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace gf::config {

std::string format_real(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buf[40];
  for (int digits = 1; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, x);
    if (std::strtod(buf, nullptr) == x) break;
  }
  std::string s(buf);
  // TOML reads "2" as an integer; keep reals recognisable as reals.
  if (s.find_first_of(".en") == std::string::npos) s += ".0";
  return s;
}

std::string quote_string(const std::string& s) {
  std::string out = "\"";
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if (c < 0x20 || c == 0x7f) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04X", unsigned(c));
          out += buf;
        } else {
          out += ch;
        }
    }
  }
  return out + "\"";
}

std::string format_value(const Value& v) {
  switch (type_of(v)) {
    case Type::Bool: return std::get<bool>(v) ? "true" : "false";
    case Type::Int: return std::to_string(std::get<int>(v));
    case Type::Real: return format_real(std::get<double>(v));
    case Type::String: return quote_string(std::get<std::string>(v));
    case Type::RealList: {
      std::string s = "[";
      const auto& xs = std::get<std::vector<double>>(v);
      for (std::size_t n = 0; n < xs.size(); ++n) s += (n ? ", " : "") + format_real(xs[n]);
      return s + "]";
    }
  }
  return {};
}

}  // namespace gf::config
