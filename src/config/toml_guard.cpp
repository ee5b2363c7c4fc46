#include "config/toml_guard.hpp"

#include <cstdio>
#include <utility>
#include <vector>

namespace gf::config {

namespace {

struct NonAscii {
  std::size_t offset;  // of the first byte
  int line, column;    // as toml++ counts them: columns in code points, from 1
  std::string name;    // "U+03A6", or "byte 0xFF" when not UTF-8
};

bool is_continuation(unsigned char c) { return (c & 0xC0) == 0x80; }

std::string code_point_name(std::string_view text, std::size_t at, std::size_t length) {
  const auto lead = static_cast<unsigned char>(text[at]);
  const int extra = lead >= 0xF0 ? 3 : lead >= 0xE0 ? 2 : lead >= 0xC0 ? 1 : -1;
  char buf[24];
  if (extra < 0 || std::size_t(extra + 1) != length) {
    std::snprintf(buf, sizeof buf, "byte 0x%02X", unsigned(lead));
    return buf;
  }
  unsigned cp = lead & (0x3Fu >> extra);
  for (int n = 1; n <= extra; ++n)
    cp = (cp << 6) | (static_cast<unsigned char>(text[at + n]) & 0x3Fu);
  std::snprintf(buf, sizeof buf, "U+%04X", cp);
  return buf;
}

// The text with each non-ASCII code point replaced by '~' (valid in strings and comments, invalid
// elsewhere), which keeps every line:column the same; and where those code points were.
std::pair<std::string, std::vector<NonAscii>> ascii_stand_in(std::string_view text) {
  std::string copy;
  std::vector<NonAscii> found;
  int line = 1, column = 1;
  for (std::size_t i = 0; i < text.size();) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c < 0x80) {
      copy += char(c);
      ++i;
      if (c == '\n') ++line, column = 1;
      else ++column;
      continue;
    }
    std::size_t end = i + 1;
    if (c >= 0xC0)
      while (end < text.size() && end - i < 4 &&
             is_continuation(static_cast<unsigned char>(text[end])))
        ++end;
    found.push_back(NonAscii{i, line, column, code_point_name(text, i, end - i)});
    copy += '~';
    ++column;
    i = end;
  }
  return {std::move(copy), std::move(found)};
}

using Region = std::pair<std::pair<int, int>, std::pair<int, int>>;  // [begin, end) as (line, col)

void collect_key_regions(const toml::node& node, std::vector<Region>& out) {
  if (const auto* t = node.as_table()) {
    for (auto&& [k, child] : *t) {
      const auto& s = k.source();
      out.push_back(
          {{int(s.begin.line), int(s.begin.column)}, {int(s.end.line), int(s.end.column)}});
      collect_key_regions(child, out);
    }
  } else if (const auto* a = node.as_array()) {
    for (const auto& item : *a) collect_key_regions(item, out);
  }
}

// True when the character at offset is the first non-blank one after a backslash that ends a
// line ("...\<newline>  §"), where toml++ checks it for whitespace.
bool follows_line_ending_backslash(std::string_view text, std::size_t offset) {
  std::size_t i = offset;
  bool crossed_newline = false;
  while (i > 0 && (text[i - 1] == ' ' || text[i - 1] == '\t' || text[i - 1] == '\r' ||
                   text[i - 1] == '\n')) {
    crossed_newline = crossed_newline || text[i - 1] == '\n';
    --i;
  }
  std::size_t backslashes = 0;
  while (i > 0 && text[i - 1] == '\\') ++backslashes, --i;
  return crossed_newline && backslashes % 2 == 1;
}

[[noreturn]] void reject(const NonAscii& at, const std::string& why) {
  const std::string message = "character " + at.name + " " + why;
  throw toml::parse_error(message.c_str(), toml::source_position{toml::source_index(at.line),
                                                                 toml::source_index(at.column)});
}

}  // namespace

toml::table parse_toml_guarded(std::string_view text, const std::string& source) {
  auto [copy, non_ascii] = ascii_stand_in(text);
  if (non_ascii.empty()) return toml::parse(text, std::string_view(source));

  toml::table stand_in;
  try {
    stand_in = toml::parse(copy, std::string_view(source));
  } catch (const toml::parse_error& err) {
    const auto& pos = err.source().begin;
    for (const auto& at : non_ascii)
      if (at.line == int(pos.line) && at.column == int(pos.column))
        reject(at, "is only allowed in strings and comments");
    throw;
  }
  std::vector<Region> keys;
  collect_key_regions(stand_in, keys);
  for (const auto& at : non_ascii) {
    const std::pair<int, int> p{at.line, at.column};
    for (const auto& [begin, end] : keys)
      if (begin <= p && p < end) reject(at, "is not allowed in keys (keys are ASCII)");
    if (follows_line_ending_backslash(text, at.offset))
      reject(at, "cannot start a line continued by a backslash (toml++ 3.3 limitation)");
  }
  return toml::parse(text, std::string_view(source));
}

}  // namespace gf::config
