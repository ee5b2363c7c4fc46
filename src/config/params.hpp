#pragma once
// Validated, typed, complete case parameters: every schema key has a value (defaults filled in)
// and the position it came from.
#include <string>
#include <vector>

#include "config/position.hpp"
#include "config/raw_case.hpp"
#include "config/schema.hpp"
#include "config/value.hpp"

namespace gf::config {

class Params {
 public:
  // Checks every entry of the case against the schema: unknown keys (with a suggestion when one
  // is close), wrong types, bounds, choices, list lengths, NaN/inf. All problems are reported in
  // one gf::InputError, one per line, each "position: key: what".
  static Params validate(const Schema& schema, const RawCase& raw);

  // Typed access. Asking for a key the schema lacks, or with the wrong type, is a programming
  // error (std::logic_error).
  double real(const std::string& key) const;
  int integer(const std::string& key) const;
  bool boolean(const std::string& key) const;
  const std::string& str(const std::string& key) const;
  const std::vector<double>& real_list(const std::string& key) const;
  const Value& value(const std::string& key) const;

  // Where the value came from: file position, --set override, or Position::in_default().
  Position where(const std::string& key) const;

  // For cross-field checks by the caller: throws gf::InputError "position: key: message".
  [[noreturn]] void fail(const std::string& key, const std::string& message) const;

  // Every schema key as TOML, sections as tables, each doc as a comment. Validating it again
  // with the same schema gives the same values.
  std::string to_toml() const;

  // Same keys and values (positions are not compared).
  bool same_values(const Params& other) const;

  const Schema& schema() const { return schema_; }

 private:
  struct Slot {
    Value value;
    Position where;
  };
  Params() = default;
  const Slot& slot(const std::string& key, Type type) const;

  Schema schema_;
  std::vector<Slot> slots_;  // parallel to schema_.specs()
};

}  // namespace gf::config
