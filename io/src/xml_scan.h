// SPDX-License-Identifier: GPL-3.0-or-later
// A minimal XML scanner for the XML readers (VTK .vtu, G+Smo): elements, attributes, character
// data, line numbers, VTK's raw <AppendedData> set aside; and the escaping the writers share.
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace ballmap::detail {

struct XmlElement {
  std::string name;
  std::vector<std::pair<std::string, std::string>> attributes;  // entities decoded
  std::string_view text;  // the first non-blank run of character data directly inside
  int line = 0;           // line of the start tag
  std::vector<XmlElement> children;

  const std::string* attribute(std::string_view key) const;  // nullptr when absent
  const XmlElement* child(std::string_view child_name) const;  // the first one, or nullptr
};

struct XmlDocument {
  XmlElement root;
  bool has_appended = false;
  std::string appended_encoding;  // the AppendedData "encoding" attribute ("raw", "base64")
  std::string_view appended;      // the bytes after AppendedData's '_' marker up to its end tag
};

// Parses a whole XML file. contents must outlive the document (text and appended view into
// it). Throws InputError(path, "line N: ...") on malformed XML or truncation.
XmlDocument parse_xml(const std::string& path, std::string_view contents);

// s with & < > " replaced by their entities, for attribute values and text.
std::string xml_escaped(const std::string& s);

}  // namespace ballmap::detail
