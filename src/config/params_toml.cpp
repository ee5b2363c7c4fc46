// Params::to_toml: the fully resolved case, readable and re-readable.
#include <map>
#include <sstream>

#include "config/params.hpp"

namespace gf::config {

namespace {

std::string parent_of(const std::string& key) {
  const auto dot = key.rfind('.');
  return dot == std::string::npos ? std::string() : key.substr(0, dot);
}

std::string last_part(const std::string& key) {
  const auto dot = key.rfind('.');
  return dot == std::string::npos ? key : key.substr(dot + 1);
}

void comment(std::ostringstream& out, const std::string& doc) {
  if (doc.empty()) return;
  std::istringstream lines(doc);
  for (std::string line; std::getline(lines, line);) out << "# " << line << "\n";
}

// Sections in schema order, each parent before its children (TOML needs a table's own keys
// written before any sub-table header, and reads more naturally that way too).
struct SectionTree {
  std::map<std::string, std::vector<std::string>> children;  // section -> sub-sections
  std::map<std::string, std::vector<std::size_t>> keys;      // section -> spec indices

  explicit SectionTree(const Schema& schema) {
    const auto& specs = schema.specs();
    for (std::size_t n = 0; n < specs.size(); ++n) {
      const std::string section = parent_of(specs[n].key);
      add(section);
      keys[section].push_back(n);
    }
  }
  void add(const std::string& section) {
    if (children.count(section)) return;
    children[section];
    if (section.empty()) return;
    const std::string up = parent_of(section);
    add(up);
    children[up].push_back(section);
  }
};

}  // namespace

std::string Params::to_toml() const {
  const SectionTree tree(schema_);
  const auto& specs = schema_.specs();
  std::ostringstream out;
  out << "# granflow case, fully resolved: every parameter, defaults included.\n";

  const auto write_keys = [&](const std::string& section) {
    const auto it = tree.keys.find(section);
    if (it == tree.keys.end()) return;
    for (const std::size_t n : it->second) {
      comment(out, specs[n].doc);
      out << last_part(specs[n].key) << " = " << format_value(slots_[n].value) << "\n";
    }
  };
  const auto write_section = [&](const auto& self, const std::string& section) -> void {
    const std::string doc = schema_.section_doc(section);
    if (tree.keys.count(section) || !doc.empty()) {
      out << "\n";
      comment(out, doc);
      out << "[" << section << "]\n";
      write_keys(section);
    }
    for (const auto& child : tree.children.at(section)) self(self, child);
  };

  write_keys("");
  if (tree.children.count(""))
    for (const auto& top : tree.children.at("")) write_section(write_section, top);
  return out.str();
}

}  // namespace gf::config
