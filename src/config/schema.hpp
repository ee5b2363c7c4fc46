#pragma once
// The declared parameters of a case: key, type, default, bounds, choices, documentation.
#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "config/value.hpp"

namespace gf::config {

struct Bound {
  double value = 0.0;
  bool inclusive = true;
};

inline constexpr int kAnyLength = -1;

struct Spec {
  std::string key;  // dotted "section.key"; sections may nest ("flow.wall.kind")
  Type type = Type::Real;
  std::string doc;
  Value fallback;                    // the default, used when the case does not set the key
  std::optional<Bound> lower, upper;  // Int and Real only
  std::vector<std::string> choices;  // String only; empty = any string
  int length = kAnyLength;           // RealList only
};

// Builder: schema.real("grid.lx", 1.0, "domain length [m]").positive();
// Declaration mistakes (bad key, duplicate, bound on a string, default out of its own bounds) are
// programming errors and throw std::logic_error, never gf::InputError.
class Schema {
 public:
  // Refines the spec just declared; valid until the next declaration.
  class Refine {
   public:
    Refine& min(double v) { return bound(true, Bound{v, true}); }     // value >= v
    Refine& max(double v) { return bound(false, Bound{v, true}); }    // value <= v
    Refine& above(double v) { return bound(true, Bound{v, false}); }  // value > v
    Refine& below(double v) { return bound(false, Bound{v, false}); }  // value < v
    Refine& positive() { return above(0.0); }
    Refine& non_negative() { return min(0.0); }

   private:
    friend class Schema;
    Refine(Schema* schema, std::size_t index) : schema_(schema), index_(index) {}
    Spec& spec();
    Refine& bound(bool is_lower, Bound b);
    Schema* schema_;
    std::size_t index_;
  };

  Refine boolean(const std::string& key, bool fallback, const std::string& doc);
  Refine integer(const std::string& key, int fallback, const std::string& doc);
  Refine real(const std::string& key, double fallback, const std::string& doc);
  Refine string(const std::string& key, const std::string& fallback, const std::string& doc);
  Refine choice(const std::string& key, const std::string& fallback,
                const std::vector<std::string>& choices, const std::string& doc);
  Refine real_list(const std::string& key, const std::vector<double>& fallback, int length,
                   const std::string& doc);
  // Optional comment for a section's table header in to_toml().
  void section(const std::string& name, const std::string& doc);

  const std::vector<Spec>& specs() const { return specs_; }
  const Spec* find(const std::string& key) const;
  // True when key names a table of the schema: a strict prefix of some spec key ("grid").
  bool is_section(const std::string& key) const { return sections_.count(key) > 0; }
  std::string section_doc(const std::string& name) const;

 private:
  Refine add(Spec spec);
  std::vector<Spec> specs_;
  std::map<std::string, std::size_t> index_;
  std::map<std::string, int> sections_;  // section -> number of specs below it
  std::map<std::string, std::string> section_docs_;
};

// Splits "a.b.c" into {"a","b","c"}; returns empty when any part is not a TOML bare key.
std::vector<std::string> split_bare_key(const std::string& key);

// Human text for what a spec accepts: "an integer >= 1", "one of \"a\", \"b\"", ...
std::string describe_expected(const Spec& spec);

// Empty when v satisfies the spec's constraints (finite, bounds, choices, length), else the
// reason, e.g. "expected an integer >= 1, got -3".
std::string check_constraints(const Spec& spec, const Value& v);

}  // namespace gf::config
