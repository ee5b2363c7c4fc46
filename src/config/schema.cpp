#include "config/schema.hpp"

#include <cmath>
#include <stdexcept>

namespace gf::config {

namespace {

bool is_bare_key_char(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' ||
         c == '-';
}

[[noreturn]] void schema_bug(const std::string& key, const std::string& what) {
  throw std::logic_error("config schema: " + key + ": " + what);
}

std::string format_bound(const Spec& spec, double x) {
  if (spec.type == Type::Int) return std::to_string(static_cast<long long>(x));
  return format_real(x);
}

}  // namespace

std::vector<std::string> split_bare_key(const std::string& key) {
  std::vector<std::string> parts(1);
  for (const char c : key) {
    if (c == '.') {
      if (parts.back().empty()) return {};
      parts.emplace_back();
    } else if (is_bare_key_char(c)) {
      parts.back() += c;
    } else {
      return {};
    }
  }
  if (parts.back().empty()) return {};
  return parts;
}

Spec& Schema::Refine::spec() { return schema_->specs_[index_]; }

Schema::Refine& Schema::Refine::bound(bool is_lower, Bound b) {
  Spec& s = spec();
  if (s.type != Type::Int && s.type != Type::Real) schema_bug(s.key, "bounds need an Int or Real");
  (is_lower ? s.lower : s.upper) = b;
  if (const auto why = check_constraints(s, s.fallback); !why.empty())
    schema_bug(s.key, "default violates its bound: " + why);
  return *this;
}

Schema::Refine Schema::add(Spec spec) {
  const auto parts = split_bare_key(spec.key);
  if (parts.empty()) schema_bug(spec.key, "not a dotted key of bare TOML names");
  if (index_.count(spec.key)) schema_bug(spec.key, "declared twice");
  if (sections_.count(spec.key)) schema_bug(spec.key, "is already a section");
  std::string prefix;
  for (std::size_t n = 0; n + 1 < parts.size(); ++n) {
    prefix += (n ? "." : "") + parts[n];
    if (index_.count(prefix)) schema_bug(spec.key, "its section " + prefix + " is already a key");
  }
  if (const auto why = check_constraints(spec, spec.fallback); !why.empty())
    schema_bug(spec.key, "bad default: " + why);
  prefix.clear();
  for (std::size_t n = 0; n + 1 < parts.size(); ++n) {
    prefix += (n ? "." : "") + parts[n];
    ++sections_[prefix];
  }
  index_[spec.key] = specs_.size();
  specs_.push_back(std::move(spec));
  return Refine(this, specs_.size() - 1);
}

Schema::Refine Schema::boolean(const std::string& key, bool fallback, const std::string& doc) {
  return add(Spec{key, Type::Bool, doc, fallback, {}, {}, {}, kAnyLength});
}
Schema::Refine Schema::integer(const std::string& key, int fallback, const std::string& doc) {
  return add(Spec{key, Type::Int, doc, fallback, {}, {}, {}, kAnyLength});
}
Schema::Refine Schema::real(const std::string& key, double fallback, const std::string& doc) {
  return add(Spec{key, Type::Real, doc, fallback, {}, {}, {}, kAnyLength});
}
Schema::Refine Schema::string(const std::string& key, const std::string& fallback,
                              const std::string& doc) {
  return add(Spec{key, Type::String, doc, fallback, {}, {}, {}, kAnyLength});
}
Schema::Refine Schema::choice(const std::string& key, const std::string& fallback,
                              const std::vector<std::string>& choices, const std::string& doc) {
  if (choices.empty()) schema_bug(key, "a choice needs at least one allowed value");
  return add(Spec{key, Type::String, doc, fallback, {}, {}, choices, kAnyLength});
}
Schema::Refine Schema::real_list(const std::string& key, const std::vector<double>& fallback,
                                 int length, const std::string& doc) {
  if (length < 0 && length != kAnyLength) schema_bug(key, "negative list length");
  return add(Spec{key, Type::RealList, doc, fallback, {}, {}, {}, length});
}

void Schema::section(const std::string& name, const std::string& doc) {
  if (split_bare_key(name).empty()) schema_bug(name, "not a dotted key of bare TOML names");
  section_docs_[name] = doc;
}

const Spec* Schema::find(const std::string& key) const {
  const auto it = index_.find(key);
  return it == index_.end() ? nullptr : &specs_[it->second];
}

std::string Schema::section_doc(const std::string& name) const {
  const auto it = section_docs_.find(name);
  return it == section_docs_.end() ? std::string() : it->second;
}

std::string describe_expected(const Spec& spec) {
  std::string s;
  switch (spec.type) {
    case Type::Bool: return "true or false";
    case Type::String: {
      if (spec.choices.empty()) return "a string";
      s = "one of ";
      for (std::size_t n = 0; n < spec.choices.size(); ++n)
        s += (n ? ", " : "") + quote_string(spec.choices[n]);
      return s;
    }
    case Type::RealList:
      if (spec.length == kAnyLength) return "a list of real numbers";
      return "a list of " + std::to_string(spec.length) +
             (spec.length == 1 ? " real number" : " real numbers");
    case Type::Int: s = "an integer"; break;
    case Type::Real: s = "a finite real number"; break;
  }
  const auto& lo = spec.lower;
  const auto& hi = spec.upper;
  if (lo && hi) {
    s += std::string(" in ") + (lo->inclusive ? "[" : "(") + format_bound(spec, lo->value) + ", " +
         format_bound(spec, hi->value) + (hi->inclusive ? "]" : ")");
  } else if (lo) {
    s += std::string(lo->inclusive ? " >= " : " > ") + format_bound(spec, lo->value);
  } else if (hi) {
    s += std::string(hi->inclusive ? " <= " : " < ") + format_bound(spec, hi->value);
  }
  return s;
}

std::string check_constraints(const Spec& spec, const Value& v) {
  const std::string expected = "expected " + describe_expected(spec) + ", got ";
  if (type_of(v) != spec.type) return expected + format_value(v);
  switch (spec.type) {
    case Type::Bool: return {};
    case Type::String: {
      if (spec.choices.empty()) return {};
      for (const auto& c : spec.choices)
        if (c == std::get<std::string>(v)) return {};
      return expected + format_value(v);
    }
    case Type::RealList: {
      const auto& xs = std::get<std::vector<double>>(v);
      for (const double x : xs)
        if (!std::isfinite(x)) return expected + format_value(v);
      if (spec.length != kAnyLength && int(xs.size()) != spec.length)
        return expected + "a list of " + std::to_string(xs.size());
      return {};
    }
    case Type::Int:
    case Type::Real: {
      const double x = spec.type == Type::Int ? double(std::get<int>(v)) : std::get<double>(v);
      const bool ok = std::isfinite(x) &&
                      (!spec.lower || (spec.lower->inclusive ? x >= spec.lower->value
                                                              : x > spec.lower->value)) &&
                      (!spec.upper || (spec.upper->inclusive ? x <= spec.upper->value
                                                              : x < spec.upper->value));
      return ok ? std::string() : expected + format_value(v);
    }
  }
  return {};
}

}  // namespace gf::config
