#pragma once
// Number and XML text helpers shared by the text outputs (history.csv, XDMF).
#include <charconv>
#include <string>

namespace gf::io {

// Shortest text that reads back as exactly the same double ("0.1", not "0.10000000000000001").
inline std::string format_double(double v) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, res.ptr);
}

// Escapes the five XML special characters for use in attribute values and text.
inline std::string xml_escape(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (const char ch : s) {
    switch (ch) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += ch;
    }
  }
  return out;
}

}  // namespace gf::io
