// SPDX-License-Identifier: GPL-3.0-or-later
#include "base64.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cstdint>

namespace ballmap::detail {

namespace {

constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
constexpr int kPad = 64;
constexpr int kInvalid = -1;

constexpr std::array<int, 256> make_values() {
  std::array<int, 256> values{};
  for (int& v : values) v = kInvalid;
  for (int i = 0; i < 64; ++i) values[static_cast<unsigned char>(kAlphabet[i])] = i;
  values['='] = kPad;
  return values;
}

constexpr std::array<int, 256> kValues = make_values();

}  // namespace

std::string base64_encode(std::string_view bytes) {
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (size_t i = 0; i < bytes.size(); i += 3) {
    const size_t n = std::min<size_t>(3, bytes.size() - i);
    uint32_t word = 0;
    for (size_t k = 0; k < 3; ++k)
      word = word << 8 | (k < n ? static_cast<unsigned char>(bytes[i + k]) : 0u);
    for (size_t k = 0; k < 4; ++k) out += k <= n ? kAlphabet[(word >> (18 - 6 * k)) & 63] : '=';
  }
  return out;
}

void Base64Decoder::decode_group(std::string& sink) {
  int values[4];
  int count = 0;
  while (count < 4) {
    while (pos_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[pos_]))) ++pos_;
    if (pos_ >= text_.size()) throw Base64Error("truncated base64 data");
    const char c = text_[pos_++];
    const int v = kValues[static_cast<unsigned char>(c)];
    if (v == kInvalid || (v == kPad && count < 2) || (count == 3 && values[2] == kPad && v != kPad)) {
      const std::string shown = std::isprint(static_cast<unsigned char>(c)) ? std::string(1, c) : "?";
      throw Base64Error("invalid base64 character '" + shown + "'");
    }
    values[count++] = v;
  }
  const int bytes = values[2] == kPad ? 1 : values[3] == kPad ? 2 : 3;
  uint32_t word = 0;
  for (int v : values) word = word << 6 | static_cast<uint32_t>(v == kPad ? 0 : v);
  for (int k = 0; k < bytes; ++k) sink += static_cast<char>((word >> (16 - 8 * k)) & 0xff);
}

std::string Base64Decoder::read(size_t n) {
  if (n > max_remaining()) throw Base64Error("truncated base64 data");
  std::string out = std::move(pending_);
  pending_.clear();
  out.reserve(n);
  while (out.size() < n) decode_group(out);
  pending_.assign(out, n);
  out.resize(n);
  return out;
}

}  // namespace ballmap::detail
