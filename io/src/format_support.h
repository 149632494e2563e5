// SPDX-License-Identifier: GPL-3.0-or-later
// Helpers shared by the Medit, Gmsh and TetGen readers and writers (internal to io/): a
// bounds-checked binary cursor, token quoting, the "dropped N triangles" note, number output.
#pragma once

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "ballmap/core/error.h"
#include "ballmap/core/tet_mesh.h"

namespace ballmap::detail {

// A token as it may be quoted in a message: at most 40 characters, non-printables as '?'.
inline std::string quoted_token(std::string_view tok) {
  std::string s;
  for (char c : tok.substr(0, 40)) s += std::isprint(static_cast<unsigned char>(c)) ? c : '?';
  if (tok.size() > 40) s += "...";
  return s;
}

// How a reader names an unexpected first token: quoted, or "binary data" when it is not text.
inline std::string describe_token(std::string_view tok) {
  for (char c : tok.substr(0, 40))
    if (!std::isprint(static_cast<unsigned char>(c))) return "binary data";
  std::string quoted = "'";
  quoted += quoted_token(tok);
  quoted += '\'';
  return quoted;
}

// Reads fixed-size numbers from a byte buffer, byte-swapping when the file's endianness
// differs; every read past the end is an InputError "byte N: file ends while reading WHAT".
class BinaryCursor {
 public:
  BinaryCursor(const std::string& path, std::string_view data, size_t offset)
      : path_(path), data_(data), pos_(offset) {}

  size_t offset() const { return pos_; }
  size_t remaining() const { return data_.size() - pos_; }
  void set_swap(bool swap) { swap_ = swap; }
  void seek(size_t offset) { pos_ = std::min(offset, data_.size()); }

  template <class T>
  T read(const char* what) {
    if (remaining() < sizeof(T)) fail(std::string("file ends while reading ") + what);
    unsigned char bytes[sizeof(T)];
    std::memcpy(bytes, data_.data() + pos_, sizeof(T));
    if (swap_) std::reverse(bytes, bytes + sizeof(T));
    pos_ += sizeof(T);
    T value;
    std::memcpy(&value, bytes, sizeof(T));
    return value;
  }

  // A signed integer stored in `width` bytes (4 or 8).
  int64_t integer(int width, const char* what) {
    return width == 8 ? read<int64_t>(what) : read<int32_t>(what);
  }

  void skip(size_t bytes, const char* what) {
    if (remaining() < bytes) fail(std::string("file ends inside ") + what);
    pos_ += bytes;
  }

  [[noreturn]] void fail(const std::string& fault) const {
    throw InputError(path_, "byte " + std::to_string(pos_) + ": " + fault);
  }

 private:
  std::string path_;
  std::string_view data_;
  size_t pos_;
  bool swap_ = false;
};

// One kind of element a reader skipped, e.g. {"triangle", "triangles", 120}.
struct DroppedElements {
  std::string singular;
  std::string plural;
  int64_t count = 0;
};

// "120 triangles and 4 hexahedra" (kinds with a zero count are left out); "" for none.
inline std::string element_list(const std::vector<DroppedElements>& elements) {
  std::vector<std::string> parts;
  for (const DroppedElements& d : elements)
    if (d.count > 0)
      parts.push_back(std::to_string(d.count) + " " + (d.count == 1 ? d.singular : d.plural));
  std::string list;
  for (size_t i = 0; i < parts.size(); ++i) {
    if (i > 0) list += i + 1 == parts.size() ? " and " : ", ";
    list += parts[i];
  }
  return list;
}

// "dropped 120 triangles and 4 hexahedra (kept 900 tets)"; "" when nothing was dropped.
inline std::string dropped_note(const std::vector<DroppedElements>& dropped, int64_t kept_tets) {
  const std::string list = element_list(dropped);
  if (list.empty()) return "";
  return "dropped " + list + " (kept " + std::to_string(kept_tets) +
         (kept_tets == 1 ? " tet)" : " tets)");
}

// Adds n elements of a kind to `elements`, merging with an entry of the same name.
inline void count_elements(std::vector<DroppedElements>& elements, const char* singular,
                           const char* plural, int64_t n) {
  if (n == 0) return;
  for (DroppedElements& d : elements)
    if (d.plural == plural) {
      d.count += n;
      return;
    }
  elements.push_back({singular, plural, n});
}

// The mesh made of #V*3 coordinates and #T*4 zero-based indices, both row by row.
inline TetMesh tet_mesh_from(const std::vector<double>& xyz, const std::vector<int>& tets) {
  TetMesh mesh;
  mesh.V = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(
      xyz.data(), static_cast<Eigen::Index>(xyz.size() / 3), 3);
  mesh.T = Eigen::Map<const Eigen::Matrix<int, Eigen::Dynamic, 4, Eigen::RowMajor>>(
      tets.data(), static_cast<Eigen::Index>(tets.size() / 4), 4);
  return mesh;
}

// How many entries of `tokens_per_entry` whitespace-separated tokens fit in `bytes` bytes:
// a bound for reserving memory before trusting a count read from the file.
inline size_t max_text_entries(size_t bytes, int64_t tokens_per_entry) {
  return (bytes + 1) / (2 * static_cast<size_t>(std::max<int64_t>(tokens_per_entry, 1)));
}

// Appends v with 17 significant digits, enough for every double to read back exactly.
inline void append_real(std::string& out, double v) {
  char buf[32];
  auto end = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 17).ptr;
  out.append(buf, end);
}

inline void append_integer(std::string& out, int64_t v) {
  char buf[24];
  auto end = std::to_chars(buf, buf + sizeof buf, v).ptr;
  out.append(buf, end);
}

// Moves `text` to `out` once it holds more than a megabyte (and always when `final`).
inline void flush_text(std::string& text, std::ostream& out, bool final = false) {
  if (final || text.size() > (1u << 20)) {
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    text.clear();
  }
}

}  // namespace ballmap::detail
