// SPDX-License-Identifier: GPL-3.0-or-later
// TextReader: a whitespace-token scanner over a whole file with line numbers, for the
// ASCII readers; every failure becomes an InputError naming the file and the line.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace ballmap {

class TextReader {
 public:
  // Reads the whole file; throws InputError if it cannot be opened.
  explicit TextReader(const std::string& path);
  // Wraps a buffer already in memory (path is used in messages only).
  TextReader(const std::string& path, std::string contents);

  const std::string& path() const { return path_; }
  const std::string& contents() const { return data_; }
  bool at_end();                  // true when only whitespace (and '#' comments if enabled) remain
  int line() const { return line_; }
  size_t offset() const { return pos_; }
  void seek(size_t offset, int line) { pos_ = offset; line_ = line; }
  void set_hash_comments(bool on) { hash_comments_ = on; }

  // Next token; throws InputError "unexpected end of file while reading WHAT".
  std::string_view token(const char* what);
  // Numbers; throw InputError "line N: expected WHAT, found 'tok'" (or end of file).
  double real(const char* what);
  int64_t integer(const char* what);
  // Rest of the current line (without the newline), advancing past it.
  std::string_view rest_of_line();

  [[noreturn]] void fail(const std::string& fault) const;  // "line N: fault"

 private:
  void skip_space();
  std::string path_;
  std::string data_;
  size_t pos_ = 0;
  int line_ = 1;
  bool hash_comments_ = false;
};

}  // namespace ballmap
