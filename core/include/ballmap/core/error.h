// SPDX-License-Identifier: GPL-3.0-or-later
// InputError: the one exception for bad user input; its message names the file,
// the fault and an offending element. The CLI maps it to exit status 2.
#pragma once

#include <stdexcept>
#include <string>

namespace ballmap {

class InputError : public std::runtime_error {
 public:
  // what() is "FILE: FAULT" (or just FAULT when file is empty).
  InputError(const std::string& file, const std::string& fault)
      : std::runtime_error(file.empty() ? fault : file + ": " + fault), file_(file), fault_(fault) {}
  const std::string& file() const { return file_; }
  const std::string& fault() const { return fault_; }

 private:
  std::string file_;
  std::string fault_;
};

}  // namespace ballmap
