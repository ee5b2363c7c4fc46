#include "config/raw_case.hpp"

#include <algorithm>
#include <fstream>
#include <sstream>
#include <string_view>

#include "config/schema.hpp"
#include "config/toml_guard.hpp"
#include "core/errors.hpp"

namespace gf::config {

namespace {

// Shows a key part as TOML would need it written.
std::string key_part(std::string_view part) {
  const std::string s(part);
  return split_bare_key(s).size() == 1 ? s : quote_string(s);
}

Position position_of(const toml::source_region& region, const std::string& source) {
  return Position{source, int(region.begin.line), int(region.begin.column)};
}

std::string other_type_name(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::date: return "date";
    case toml::node_type::time: return "time";
    case toml::node_type::date_time: return "date-time";
    default: return "unknown";
  }
}

// The value of one node; tables get kind Table and no contents (those become entries).
// forced: the position to give everything (an override), else the node's own.
RawValue convert(const toml::node& node, const std::string& source, const Position* forced) {
  RawValue v;
  v.where = forced ? *forced : position_of(node.source(), source);
  if (const auto* x = node.as_boolean()) {
    v.kind = RawValue::Kind::Bool, v.boolean = x->get();
  } else if (const auto* i = node.as_integer()) {
    v.kind = RawValue::Kind::Int, v.integer = i->get();
  } else if (const auto* r = node.as_floating_point()) {
    v.kind = RawValue::Kind::Real, v.real = r->get();
  } else if (const auto* s = node.as_string()) {
    v.kind = RawValue::Kind::String, v.text = s->get();
  } else if (const auto* a = node.as_array()) {
    v.kind = RawValue::Kind::Array;
    for (const auto& item : *a) v.items.push_back(convert(item, source, forced));
  } else if (node.is_table()) {
    v.kind = RawValue::Kind::Table;
  } else {
    v.kind = RawValue::Kind::Other, v.text = other_type_name(node);
  }
  return v;
}

// Appends key (and everything below it, when it is a table) to out.
void flatten(const std::string& key, const Position& key_where, const toml::node& node,
             const std::string& source, const Position* forced, std::vector<RawEntry>& out) {
  out.push_back(RawEntry{key, forced ? *forced : key_where, convert(node, source, forced), {}});
  if (const auto* t = node.as_table()) {
    for (auto&& [k, child] : *t)
      flatten(key + "." + key_part(k.str()), position_of(k.source(), source), child, source, forced,
              out);
  }
}

[[noreturn]] void syntax_error(const toml::parse_error& err, const std::string& source) {
  throw InputError(position_of(err.source(), source).str() +
                   ": TOML syntax error: " + std::string(err.description()));
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return {};
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

// "--set #2 (grid.nx=abc)", printable and short whatever was typed.
std::string override_label(std::size_t index, const std::string& text) {
  std::string shown;
  for (const char c : text) {
    if (shown.size() >= 60) {
      shown += "...";
      break;
    }
    const auto u = static_cast<unsigned char>(c);
    shown += (u < 0x20 || u == 0x7f) ? '?' : c;
  }
  return "--set #" + std::to_string(index + 1) + " (" + shown + ")";
}

// True when an unquoted override value can stand as a string exactly as typed.
bool usable_unquoted(const std::string& text) {
  if (text.empty() || std::string_view("\"'[{").find(text[0]) != std::string_view::npos)
    return false;
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if ((u < 0x20 && c != '\t') || u == 0x7f) return false;
  }
  try {  // toml++ checks the UTF-8.
    const toml::table checked = parse_toml_guarded("v = " + quote_string(text), "--set");
    (void)checked;
  } catch (const toml::parse_error&) {
    return false;
  }
  return true;
}

[[noreturn]] void malformed(const Position& where, const std::string& why) {
  throw InputError(where.str() + ": " + why);
}

// Entries for one override; throws InputError when it is malformed.
std::vector<RawEntry> parse_override(std::size_t index, const std::string& text) {
  const Position where{override_label(index, text), 0, 0};
  const auto eq = text.find('=');
  if (eq == std::string::npos) malformed(where, "expected section.key=value");
  const std::string key = trim(text.substr(0, eq));
  const std::string value_text = trim(text.substr(eq + 1));
  if (key.empty()) malformed(where, "missing key before '='");
  if (split_bare_key(key).empty())
    malformed(where, "'" + key + "' is not a dotted key of letters, digits, '_' and '-'");
  if (value_text.empty()) malformed(where, key + ": missing value after '='");

  std::vector<RawEntry> out;
  try {
    const toml::table parsed = parse_toml_guarded("v = " + value_text, where.source);
    const toml::node* node = parsed.get("v");
    if (parsed.size() != 1 || node == nullptr)
      malformed(where, key + ": the value is not a single TOML value");
    flatten(key, where, *node, where.source, &where, out);
  } catch (const toml::parse_error&) {
    if (!usable_unquoted(value_text))
      malformed(where, key + ": the value is not a TOML value (strings may need quotes)");
    RawValue bare;
    bare.kind = RawValue::Kind::Bare, bare.text = value_text, bare.where = where;
    out.push_back(RawEntry{key, where, bare, {}});
  }
  if (out.front().value.kind != RawValue::Kind::Bare && usable_unquoted(value_text))
    out.front().unquoted = value_text;
  return out;
}

bool is_below(const std::string& key, const std::string& ancestor) {
  return key.size() > ancestor.size() && key.compare(0, ancestor.size(), ancestor) == 0 &&
         key[ancestor.size()] == '.';
}

// An override replaces what the case had at its key (and below), and any value standing where
// the override needs a table.
void apply(std::vector<RawEntry>& entries, std::vector<RawEntry> added) {
  const std::string& key = added.front().key;
  entries.erase(std::remove_if(entries.begin(), entries.end(),
                               [&](const RawEntry& e) {
                                 return e.key == key || is_below(e.key, key) ||
                                        (is_below(key, e.key) &&
                                         e.value.kind != RawValue::Kind::Table);
                               }),
                entries.end());
  entries.insert(entries.end(), added.begin(), added.end());
}

}  // namespace

RawCase RawCase::from_file(const std::string& path, const std::vector<std::string>& overrides) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the case file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(path + ": cannot read the case file");
  return from_string(text.str(), path, overrides);
}

RawCase RawCase::from_string(const std::string& toml_text, const std::string& source_name,
                             const std::vector<std::string>& overrides) {
  RawCase rc;
  try {
    const toml::table root = parse_toml_guarded(toml_text, source_name);
    for (auto&& [k, node] : root)
      flatten(key_part(k.str()), position_of(k.source(), source_name), node, source_name, nullptr,
              rc.entries_);
  } catch (const toml::parse_error& err) {
    syntax_error(err, source_name);
  }
  // toml++ keeps tables sorted by key; messages read better in file order.
  std::stable_sort(rc.entries_.begin(), rc.entries_.end(),
                   [](const RawEntry& a, const RawEntry& b) {
                     return std::pair(a.key_where.line, a.key_where.column) <
                            std::pair(b.key_where.line, b.key_where.column);
                   });

  std::string problems;
  for (std::size_t n = 0; n < overrides.size(); ++n) {
    try {
      apply(rc.entries_, parse_override(n, overrides[n]));
    } catch (const InputError& e) {
      problems += (problems.empty() ? "" : "\n") + std::string(e.what());
    }
  }
  if (!problems.empty()) throw InputError(problems);
  return rc;
}

const RawEntry* RawCase::find(const std::string& key) const {
  for (const auto& e : entries_)
    if (e.key == key) return &e;
  return nullptr;
}

std::string RawCase::get_string(const std::string& key, const std::string& fallback) const {
  const RawEntry* e = find(key);
  if (e == nullptr) return fallback;
  if (e->value.kind == RawValue::Kind::String || e->value.kind == RawValue::Kind::Bare)
    return e->value.text;
  if (!e->unquoted.empty()) return e->unquoted;
  return fallback;
}

}  // namespace gf::config
