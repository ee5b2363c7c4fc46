#pragma once
// A small strict XML reader for tests: enough to prove a document is well formed (one root,
// matching tags, quoted unique attributes, known entities) and to walk its element tree.
#include <cctype>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace gf::test {

struct XmlNode {
  std::string name;
  std::map<std::string, std::string> attrs;
  std::string text;  // concatenated character data, entities decoded
  std::vector<XmlNode> children;

  std::vector<const XmlNode*> all(const std::string& child_name) const {
    std::vector<const XmlNode*> out;
    for (const XmlNode& c : children)
      if (c.name == child_name) out.push_back(&c);
    return out;
  }
};

class XmlReader {
 public:
  explicit XmlReader(const std::string& text) : s_(text) {}

  XmlNode parse() {
    skip_misc();
    if (!at("<")) fail("no root element");
    XmlNode root = element();
    skip_misc();
    if (pos_ != s_.size()) fail("content after the root element");
    return root;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error("XML error at offset " + std::to_string(pos_) + ": " + what);
  }
  bool at(const char* tok) const { return s_.compare(pos_, std::char_traits<char>::length(tok), tok) == 0; }
  void skip_space() {
    while (pos_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[pos_]))) ++pos_;
  }
  void skip_past(const char* tok) {
    const size_t p = s_.find(tok, pos_);
    if (p == std::string::npos) fail(std::string("missing ") + tok);
    pos_ = p + std::char_traits<char>::length(tok);
  }
  // Prolog, DOCTYPE (with an internal subset in brackets), comments and whitespace.
  void skip_misc() {
    for (;;) {
      skip_space();
      if (at("<?")) skip_past("?>");
      else if (at("<!--")) skip_past("-->");
      else if (at("<!DOCTYPE")) {
        const size_t open = s_.find('[', pos_), close = s_.find('>', pos_);
        if (open != std::string::npos && open < close) { pos_ = open; skip_past("]"); skip_past(">"); }
        else skip_past(">");
      } else return;
    }
  }
  std::string name() {
    const size_t start = pos_;
    while (pos_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[pos_])) ||
                                s_[pos_] == '_' || s_[pos_] == ':' || s_[pos_] == '-' || s_[pos_] == '.'))
      ++pos_;
    if (pos_ == start) fail("expected a name");
    return s_.substr(start, pos_ - start);
  }
  std::string decode(const std::string& raw) const {
    std::string out;
    for (size_t p = 0; p < raw.size(); ++p) {
      if (raw[p] == '<') fail("'<' in character data");
      if (raw[p] != '&') { out += raw[p]; continue; }
      const size_t semi = raw.find(';', p);
      if (semi == std::string::npos) fail("unterminated entity");
      const std::string ent = raw.substr(p + 1, semi - p - 1);
      static const std::map<std::string, char> known = {
          {"amp", '&'}, {"lt", '<'}, {"gt", '>'}, {"quot", '"'}, {"apos", '\''}};
      const auto it = known.find(ent);
      if (it == known.end()) fail("unknown entity &" + ent + ";");
      out += it->second;
      p = semi;
    }
    return out;
  }
  XmlNode element() {
    ++pos_;  // '<'
    XmlNode node;
    node.name = name();
    for (;;) {
      skip_space();
      if (at("/>")) { pos_ += 2; return node; }
      if (at(">")) { ++pos_; break; }
      const std::string key = name();
      skip_space();
      if (!at("=")) fail("attribute " + key + " without '='");
      ++pos_;
      skip_space();
      if (!at("\"") && !at("'")) fail("attribute " + key + " not quoted");
      const char quote = s_[pos_++];
      const size_t end = s_.find(quote, pos_);
      if (end == std::string::npos) fail("unterminated attribute " + key);
      if (!node.attrs.emplace(key, decode(s_.substr(pos_, end - pos_))).second)
        fail("duplicate attribute " + key);
      pos_ = end + 1;
    }
    for (;;) {
      const size_t lt = s_.find('<', pos_);
      if (lt == std::string::npos) fail("unclosed element " + node.name);
      node.text += decode(s_.substr(pos_, lt - pos_));
      pos_ = lt;
      if (at("<!--")) { skip_past("-->"); continue; }
      if (at("</")) {
        pos_ += 2;
        if (name() != node.name) fail("end tag does not match <" + node.name + ">");
        skip_space();
        if (!at(">")) fail("bad end tag");
        ++pos_;
        return node;
      }
      node.children.push_back(element());
    }
  }

  const std::string& s_;
  size_t pos_ = 0;
};

inline XmlNode parse_xml(const std::string& text) { return XmlReader(text).parse(); }

}  // namespace gf::test
