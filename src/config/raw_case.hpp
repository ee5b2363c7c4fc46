#pragma once
// A case file parsed as TOML with --set overrides applied: every key with its value and position,
// not yet checked against a schema.
#include <cstdint>
#include <string>
#include <vector>

#include "config/position.hpp"

namespace gf::config {

struct RawValue {
  enum class Kind { Bool, Int, Real, String, Array, Table, Bare, Other };
  Kind kind = Kind::Other;
  bool boolean = false;
  std::int64_t integer = 0;
  double real = 0.0;
  std::string text;             // String/Bare: the text; Other: the TOML type ("date-time")
  std::vector<RawValue> items;  // Array: the elements
  Position where;               // of the value itself
};

struct RawEntry {
  std::string key;     // dotted; parts that are not bare TOML keys are shown quoted
  Position key_where;  // of the key, for "unknown key"
  RawValue value;      // tables are entries too (kind Table), followed by their contents
  // --set only: the value as typed, when it was unquoted and can be taken as a string as it is
  // (--set case.name=run2 or --set case.name=2024 for a string key).
  std::string unquoted;
};

class RawCase {
 public:
  // Overrides are "section.key=value" with a TOML value, applied in order (later ones win).
  // TOML syntax errors and malformed overrides throw gf::InputError naming the position.
  static RawCase from_file(const std::string& path, const std::vector<std::string>& overrides);
  static RawCase from_string(const std::string& toml_text, const std::string& source_name,
                             const std::vector<std::string>& overrides);

  // The string at key (for choosing a schema, e.g. "case.scene"), else fallback.
  std::string get_string(const std::string& key, const std::string& fallback) const;

  const RawEntry* find(const std::string& key) const;
  // File entries in file order, then override entries in the order given.
  const std::vector<RawEntry>& entries() const { return entries_; }

 private:
  std::vector<RawEntry> entries_;
};

}  // namespace gf::config
