// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/io/text_reader.h"

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "ballmap/core/error.h"

namespace ballmap {

namespace {
std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open file for reading");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string printable(std::string_view tok) {
  std::string s;
  for (char c : tok.substr(0, 40)) s += std::isprint(static_cast<unsigned char>(c)) ? c : '?';
  if (tok.size() > 40) s += "...";
  return s;
}

// from_chars does not take the explicit '+' sign that printf("%+e") and Fortran writers emit.
std::string_view without_plus(std::string_view tok) {
  return tok.size() > 1 && tok[0] == '+' && tok[1] != '-' ? tok.substr(1) : tok;
}
}  // namespace

TextReader::TextReader(const std::string& path) : path_(path), data_(slurp(path)) {}
TextReader::TextReader(const std::string& path, std::string contents)
    : path_(path), data_(std::move(contents)) {}

void TextReader::skip_space() {
  while (pos_ < data_.size()) {
    char c = data_[pos_];
    if (c == '\n') {
      ++line_;
      ++pos_;
    } else if (std::isspace(static_cast<unsigned char>(c))) {
      ++pos_;
    } else if (hash_comments_ && c == '#') {
      while (pos_ < data_.size() && data_[pos_] != '\n') ++pos_;
    } else {
      break;
    }
  }
}

bool TextReader::at_end() {
  skip_space();
  return pos_ >= data_.size();
}

std::string_view TextReader::token(const char* what) {
  skip_space();
  if (pos_ >= data_.size()) fail(std::string("unexpected end of file while reading ") + what);
  size_t start = pos_;
  while (pos_ < data_.size() && !std::isspace(static_cast<unsigned char>(data_[pos_]))) ++pos_;
  return std::string_view(data_).substr(start, pos_ - start);
}

double TextReader::real(const char* what) {
  std::string_view tok = token(what);
  const std::string_view digits = without_plus(tok);
  double v = 0;
  auto [p, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), v);
  if (ec == std::errc::result_out_of_range) {
    // from_chars rejects denormals and overflow; strtod gives the IEEE value (0 or inf).
    v = std::strtod(std::string(tok).c_str(), nullptr);
  } else if (ec != std::errc() || p != digits.data() + digits.size()) {
    // Accept the spellings other writers use for non-finite values so the check can name them.
    std::string low;
    for (char c : tok) low += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (low == "nan" || low == "-nan" || low == "+nan") return std::nan("");
    if (low == "inf" || low == "+inf" || low == "infinity") return INFINITY;
    if (low == "-inf" || low == "-infinity") return -INFINITY;
    fail(std::string("expected ") + what + ", found '" + printable(tok) + "'");
  }
  return v;
}

int64_t TextReader::integer(const char* what) {
  std::string_view tok = token(what);
  const std::string_view digits = without_plus(tok);
  int64_t v = 0;
  auto [p, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), v);
  if (ec != std::errc() || p != digits.data() + digits.size())
    fail(std::string("expected ") + what + " (an integer), found '" + printable(tok) + "'");
  return v;
}

std::string_view TextReader::rest_of_line() {
  size_t start = pos_;
  while (pos_ < data_.size() && data_[pos_] != '\n') ++pos_;
  std::string_view r = std::string_view(data_).substr(start, pos_ - start);
  if (pos_ < data_.size()) {
    ++pos_;
    ++line_;
  }
  if (!r.empty() && r.back() == '\r') r.remove_suffix(1);
  return r;
}

void TextReader::fail(const std::string& fault) const {
  throw InputError(path_, "line " + std::to_string(line_) + ": " + fault);
}

}  // namespace ballmap
