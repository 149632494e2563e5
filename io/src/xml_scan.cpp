// SPDX-License-Identifier: GPL-3.0-or-later
#include "xml_scan.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>

#include "ballmap/core/error.h"

namespace ballmap::detail {

namespace {

bool is_space(char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; }

bool is_name_char(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == ':' || c == '-' || c == '.';
}

bool all_space(std::string_view s) { return std::all_of(s.begin(), s.end(), is_space); }

std::string printable(std::string_view s) {
  std::string out;
  for (char c : s.substr(0, 20)) out += std::isprint(static_cast<unsigned char>(c)) ? c : '?';
  return out;
}

// Replaces the five predefined entities and numeric character references below 128.
std::string decode_entities(std::string_view raw) {
  static const std::pair<std::string_view, char> named[] = {
      {"&lt;", '<'}, {"&gt;", '>'}, {"&amp;", '&'}, {"&quot;", '"'}, {"&apos;", '\''}};
  std::string out;
  for (size_t i = 0; i < raw.size(); ++i) {
    bool replaced = false;
    if (raw[i] == '&') {
      for (const auto& [entity, c] : named)
        if (raw.substr(i, entity.size()) == entity) {
          out += c;
          i += entity.size() - 1;
          replaced = true;
          break;
        }
      const size_t semi = raw.find(';', i);
      if (!replaced && raw.substr(i, 2) == "&#" && semi != std::string_view::npos) {
        const bool hex = raw.substr(i, 3) == "&#x";
        const std::string digits(raw.substr(i + (hex ? 3 : 2), semi - i - (hex ? 3 : 2)));
        char* end = nullptr;
        const long code = std::strtol(digits.c_str(), &end, hex ? 16 : 10);
        if (!digits.empty() && *end == '\0' && code > 0 && code < 128) {
          out += static_cast<char>(code);
          i = semi;
          replaced = true;
        }
      }
    }
    if (!replaced) out += raw[i];
  }
  return out;
}

class XmlScanner {
 public:
  XmlScanner(const std::string& path, std::string_view s) : path_(path), s_(s) {}
  XmlDocument parse();

 private:
  int line_at(size_t pos);
  [[noreturn]] void fail(size_t pos, const std::string& fault);
  size_t skip_past(size_t pos, std::string_view terminator, const char* what);
  size_t skip_space(size_t pos) const;
  std::string name_at(size_t& pos);
  size_t start_tag(size_t pos, XmlElement& e, bool& self_closing);
  size_t end_tag(size_t pos, std::vector<XmlElement*>& open);
  size_t appended_data(size_t pos, XmlDocument& doc);

  const std::string& path_;
  std::string_view s_;
  size_t counted_pos_ = 0;
  int counted_line_ = 1;
};

int XmlScanner::line_at(size_t pos) {
  pos = std::min(pos, s_.size());
  if (pos < counted_pos_) {
    counted_pos_ = 0;
    counted_line_ = 1;
  }
  counted_line_ += static_cast<int>(std::count(s_.begin() + counted_pos_, s_.begin() + pos, '\n'));
  counted_pos_ = pos;
  return counted_line_;
}

void XmlScanner::fail(size_t pos, const std::string& fault) {
  throw InputError(path_, "line " + std::to_string(line_at(pos)) + ": " + fault);
}

size_t XmlScanner::skip_past(size_t pos, std::string_view terminator, const char* what) {
  const size_t end = s_.find(terminator, pos);
  if (end == std::string_view::npos) fail(pos, std::string("unterminated ") + what + " (file truncated?)");
  return end + terminator.size();
}

size_t XmlScanner::skip_space(size_t pos) const {
  while (pos < s_.size() && is_space(s_[pos])) ++pos;
  return pos;
}

std::string XmlScanner::name_at(size_t& pos) {
  const size_t start = pos;
  while (pos < s_.size() && is_name_char(s_[pos])) ++pos;
  if (pos == start) {
    if (pos >= s_.size()) fail(pos, "file ends inside a tag (truncated?)");
    fail(pos, "malformed XML tag near '" + printable(s_.substr(start)) + "'");
  }
  return std::string(s_.substr(start, pos - start));
}

// Parses "<name a="v" ...>" or ".../>" at pos; returns the position after it.
size_t XmlScanner::start_tag(size_t pos, XmlElement& e, bool& self_closing) {
  e.line = line_at(pos);
  ++pos;
  e.name = name_at(pos);
  while (true) {
    pos = skip_space(pos);
    if (pos >= s_.size()) fail(pos, "file ends inside the <" + e.name + "> tag (truncated?)");
    if (s_[pos] == '>') {
      self_closing = false;
      return pos + 1;
    }
    if (s_.substr(pos, 2) == "/>") {
      self_closing = true;
      return pos + 2;
    }
    std::string key = name_at(pos);
    pos = skip_space(pos);
    if (pos >= s_.size() || s_[pos] != '=')
      fail(pos, "attribute " + key + " of <" + e.name + "> has no value");
    pos = skip_space(pos + 1);
    if (pos >= s_.size() || (s_[pos] != '"' && s_[pos] != '\''))
      fail(pos, "attribute " + key + " of <" + e.name + "> is not quoted");
    const size_t close = s_.find(s_[pos], pos + 1);
    if (close == std::string_view::npos) fail(pos, "file ends inside an attribute value (truncated?)");
    e.attributes.emplace_back(std::move(key), decode_entities(s_.substr(pos + 1, close - pos - 1)));
    pos = close + 1;
  }
}

size_t XmlScanner::end_tag(size_t pos, std::vector<XmlElement*>& open) {
  const size_t start = pos;
  pos += 2;
  const std::string name = name_at(pos);
  pos = skip_space(pos);
  if (pos >= s_.size() || s_[pos] != '>') fail(pos, "malformed end tag </" + name + ">");
  if (open.empty()) fail(start, "end tag </" + name + "> without a start tag");
  if (open.back()->name != name)
    fail(start, "end tag </" + name + "> where </" + open.back()->name + "> was expected");
  open.pop_back();
  return pos + 1;
}

// After the <AppendedData> start tag: finds the '_' marker and the last end tag.
size_t XmlScanner::appended_data(size_t pos, XmlDocument& doc) {
  static constexpr std::string_view kEnd = "</AppendedData>";
  pos = skip_space(pos);
  if (pos >= s_.size() || s_[pos] != '_') fail(pos, "<AppendedData> does not start with the '_' marker");
  const size_t end = s_.rfind(kEnd);
  if (end == std::string_view::npos || end < pos)
    fail(pos, "<AppendedData> has no end tag (file truncated?)");
  doc.has_appended = true;
  doc.appended = s_.substr(pos + 1, end - pos - 1);
  return end + kEnd.size();
}

XmlDocument XmlScanner::parse() {
  XmlDocument doc;
  std::vector<XmlElement*> open;
  bool root_seen = false;
  size_t pos = s_.substr(0, 3) == "\xEF\xBB\xBF" ? 3 : 0;
  while (true) {
    const size_t lt = s_.find('<', pos);
    const std::string_view text = s_.substr(pos, (lt == std::string_view::npos ? s_.size() : lt) - pos);
    if (!open.empty()) {
      XmlElement* top = open.back();
      if (all_space(top->text)) top->text = text;  // VTK may put <InformationKey>s before the data
    } else if (!root_seen && !all_space(text)) {
      fail(pos, "is not an XML file (it starts with '" + printable(s_.substr(skip_space(pos))) + "')");
    }
    if (lt == std::string_view::npos) break;
    pos = lt;
    const std::string_view rest = s_.substr(pos);
    if (rest.substr(0, 2) == "<?") {
      pos = skip_past(pos, "?>", "<? declaration");
    } else if (rest.substr(0, 4) == "<!--") {
      pos = skip_past(pos, "-->", "comment");
    } else if (rest.substr(0, 9) == "<![CDATA[") {
      pos = skip_past(pos, "]]>", "CDATA section");
      if (!open.empty() && all_space(open.back()->text))
        open.back()->text = s_.substr(lt + 9, pos - 3 - lt - 9);
    } else if (rest.substr(0, 2) == "<!") {
      pos = skip_past(pos, ">", "<! declaration");
    } else if (rest.substr(0, 2) == "</") {
      pos = end_tag(pos, open);
    } else {
      XmlElement element;
      bool self_closing = false;
      pos = start_tag(pos, element, self_closing);
      XmlElement* placed = nullptr;
      if (open.empty()) {
        if (root_seen) fail(lt, "a second root element <" + element.name + ">");
        root_seen = true;
        doc.root = std::move(element);
        placed = &doc.root;
      } else {
        open.back()->children.push_back(std::move(element));
        placed = &open.back()->children.back();
      }
      if (self_closing) continue;
      if (placed->name == "AppendedData") {
        const std::string* encoding = placed->attribute("encoding");
        doc.appended_encoding = encoding ? *encoding : "raw";
        pos = appended_data(pos, doc);
      } else {
        open.push_back(placed);
      }
    }
  }
  if (!open.empty()) fail(s_.size(), "file ends inside <" + open.back()->name + "> (truncated?)");
  if (!root_seen) fail(s_.size(), "is not an XML file (no element found)");
  return doc;
}

}  // namespace

const std::string* XmlElement::attribute(std::string_view key) const {
  for (const auto& [k, v] : attributes)
    if (k == key) return &v;
  return nullptr;
}

const XmlElement* XmlElement::child(std::string_view child_name) const {
  for (const XmlElement& c : children)
    if (c.name == child_name) return &c;
  return nullptr;
}

XmlDocument parse_xml(const std::string& path, std::string_view contents) {
  return XmlScanner(path, contents).parse();
}

std::string xml_escaped(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

}  // namespace ballmap::detail
