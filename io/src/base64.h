// SPDX-License-Identifier: GPL-3.0-or-later
// Base64 (RFC 4648) for the VTK XML formats: an encoder, and a streaming decoder that reads
// concatenated padded chunks as one byte stream (VTK encodes a header and its data apart).
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>

namespace ballmap::detail {

// Thrown by Base64Decoder for a character outside the alphabet or text that ends too soon.
class Base64Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

std::string base64_encode(std::string_view bytes);

class Base64Decoder {
 public:
  explicit Base64Decoder(std::string_view text) : text_(text) {}
  // The next n decoded bytes; whitespace is skipped, '=' padding may end any 4-character group.
  std::string read(size_t n);
  // An upper bound on the bytes left, for checking sizes before allocating.
  size_t max_remaining() const { return (text_.size() - pos_) / 4 * 3 + 3 + pending_.size(); }

 private:
  void decode_group(std::string& sink);  // appends the next group's 1 to 3 bytes
  std::string_view text_;
  size_t pos_ = 0;
  std::string pending_;  // decoded bytes not yet handed out (at most 2)
};

}  // namespace ballmap::detail
