// SPDX-License-Identifier: GPL-3.0-or-later
#include <climits>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "ballmap/core/error.h"
#include "ballmap/io/atomic_write.h"
#include "ballmap/io/text_reader.h"
#include "format_support.h"
#include "formats.h"

namespace ballmap::detail {

namespace {

// GmfKwdCod values of libMeshb that the reader treats specially.
constexpr int kGmfDimension = 3;
constexpr int kGmfVertices = 4;
constexpr int kGmfTriangles = 6;
constexpr int kGmfTetrahedra = 8;
constexpr int kGmfTetrahedraP2 = 30;
constexpr int kGmfEnd = 54;

// A Medit section made of a count and that many fixed-size entries.
struct MeditSection {
  const char* name;      // ASCII keyword
  int code;              // binary keyword code (libMeshb GmfKwdCod)
  int ints;              // integers per entry, the reference included
  int reals;             // reals per entry besides `dimension_reals`
  bool dimension_reals;  // entries also hold one real per space dimension
  const char* singular;  // what an entry is, for messages
  const char* plural;
  bool noted;            // an element kind whose dropping the notes report
};

// The sections this reader knows (libMeshb's GmfKwdFmt table); Hexaedra is an old spelling.
constexpr MeditSection kSections[] = {
    {"Vertices", kGmfVertices, 1, 0, true, "vertex", "vertices", false},
    {"Edges", 5, 3, 0, false, "edge", "edges", true},
    {"Triangles", kGmfTriangles, 4, 0, false, "triangle", "triangles", false},
    {"Quadrilaterals", 7, 5, 0, false, "quadrilateral", "quadrilaterals", true},
    {"Tetrahedra", kGmfTetrahedra, 5, 0, false, "tetrahedron", "tetrahedra", false},
    {"Prisms", 9, 7, 0, false, "prism", "prisms", true},
    {"Hexahedra", 10, 9, 0, false, "hexahedron", "hexahedra", true},
    {"Hexaedra", 10, 9, 0, false, "hexahedron", "hexahedra", true},
    {"Corners", 13, 1, 0, false, "corner", "corners", false},
    {"Ridges", 14, 1, 0, false, "ridge", "ridges", false},
    {"RequiredVertices", 15, 1, 0, false, "required vertex", "required vertices", false},
    {"RequiredEdges", 16, 1, 0, false, "required edge", "required edges", false},
    {"RequiredTriangles", 17, 1, 0, false, "required triangle", "required triangles", false},
    {"RequiredQuadrilaterals", 18, 1, 0, false, "required quadrilateral",
     "required quadrilaterals", false},
    {"TangentAtEdgeVertices", 19, 3, 0, false, "tangent reference", "tangent references", false},
    {"NormalAtVertices", 20, 2, 0, false, "normal reference", "normal references", false},
    {"NormalAtTriangleVertices", 21, 3, 0, false, "normal reference", "normal references",
     false},
    {"TrianglesP2", 24, 7, 0, false, "second-order triangle", "second-order triangles", true},
    {"EdgesP2", 25, 4, 0, false, "second-order edge", "second-order edges", true},
    {"QuadrilateralsQ2", 27, 10, 0, false, "second-order quadrilateral",
     "second-order quadrilaterals", true},
    {"TetrahedraP2", kGmfTetrahedraP2, 11, 0, false, "second-order tetrahedron",
     "second-order tetrahedra", false},
    {"HexahedraQ2", 33, 28, 0, false, "second-order hexahedron", "second-order hexahedra", true},
    {"Pyramids", 49, 6, 0, false, "pyramid", "pyramids", true},
    {"Tangents", 59, 0, 0, true, "tangent", "tangents", false},
    {"Normals", 60, 0, 0, true, "normal", "normals", false},
    {"TangentAtVertices", 61, 2, 0, false, "tangent reference", "tangent references", false},
};

const MeditSection* section_named(std::string_view name) {
  for (const MeditSection& s : kSections)
    if (name == s.name) return &s;
  return nullptr;
}

const MeditSection* section_coded(int64_t code) {
  for (const MeditSection& s : kSections)
    if (code == s.code) return &s;
  return nullptr;
}

bool is_keyword(std::string_view word) {
  return word == "End" || word == "Dimension" || word == "MeshVersionFormatted" ||
         word == "AngleOfCornerBound" || word == "Identifier" || word == "Geometry" ||
         section_named(word) != nullptr;
}

// What either reader found, before it becomes a MeshFile.
struct MeditContent {
  std::vector<double> xyz;
  std::vector<int> tets;
  bool has_vertices = false;
  bool has_tets = false;
  int64_t second_order_tets = 0;
  int64_t triangles = 0;
  std::vector<DroppedElements> dropped;

  void count_skipped(const MeditSection& s, int64_t n) {
    if (s.code == kGmfTriangles) triangles += n;
    if (s.noted) count_elements(dropped, s.singular, s.plural, n);
  }
};

// A zero-based index from a one-based one, as long as it fits in an int.
template <class Fail>
int zero_based(int64_t one_based, Fail&& fail) {
  if (one_based - 1 < INT_MIN || one_based - 1 > INT_MAX)
    fail("vertex index " + std::to_string(one_based) + " does not fit in a 32-bit integer");
  return static_cast<int>(one_based - 1);
}

std::string truncated(const MeditSection& s, int64_t read, int64_t count) {
  return std::string("file ends inside the ") + s.name + " section: read " +
         std::to_string(read) + " of " + std::to_string(count) + " " + s.plural;
}

// ---- ASCII .mesh ----

class AsciiMeditReader {
 public:
  explicit AsciiMeditReader(TextReader reader) : r_(std::move(reader)) {
    r_.set_hash_comments(true);
  }

  MeditContent read() {
    read_version();
    while (!r_.at_end()) {
      std::string_view keyword = r_.token("a keyword");
      if (keyword == "End") break;
      read_keyword(keyword);
    }
    return std::move(content_);
  }

 private:
  void read_version() {
    if (r_.at_end()) throw InputError(r_.path(), "file is empty");
    std::string_view first = r_.token("MeshVersionFormatted");
    if (first != "MeshVersionFormatted")
      throw InputError(r_.path(), "not a Medit mesh: expected MeshVersionFormatted, found " +
                                      describe_token(first));
    int64_t version = r_.integer("the version after MeshVersionFormatted");
    if (version < 1 || version > 4)
      r_.fail("unsupported MeshVersionFormatted " + std::to_string(version) + " (expected 1 to 4)");
  }

  void read_keyword(std::string_view keyword) {
    if (keyword == "Dimension") return read_dimension();
    if (keyword == "AngleOfCornerBound") {
      r_.real("the AngleOfCornerBound value");
      return;
    }
    if (keyword == "Identifier" || keyword == "Geometry") return skip_string_line();
    const MeditSection* s = section_named(keyword);
    if (s == nullptr) r_.fail("unknown Medit keyword '" + quoted_token(keyword) + "'");
    if (s->dimension_reals && dim_ == 0) r_.fail(std::string(s->name) + " section before Dimension");
    if (s->code == kGmfVertices) return read_vertices(*s);
    if (s->code == kGmfTetrahedra || s->code == kGmfTetrahedraP2) return read_tets(*s);
    skip_section(*s);
  }

  void read_dimension() {
    int64_t dim = r_.integer("the dimension");
    if (dim != 3)
      r_.fail("Dimension " + std::to_string(dim) + " is not supported: ballmap reads 3D tet meshes");
    dim_ = 3;
  }

  // The string follows the keyword on its line or on the next one.
  void skip_string_line() {
    if (r_.rest_of_line().find_first_not_of(" \t\r") != std::string_view::npos) return;
    if (!r_.at_end()) r_.rest_of_line();
  }

  int64_t read_count(const MeditSection& s) {
    int64_t n = r_.integer((std::string("the number of ") + s.plural).c_str());
    if (n < 0) r_.fail(std::string("negative ") + s.name + " count " + std::to_string(n));
    if (n > INT_MAX)
      r_.fail(std::string(s.name) + " count " + std::to_string(n) + " is too large");
    return n;
  }

  // Before each token of entry `read` of `count`: the file must go on.
  void expect_more(const MeditSection& s, int64_t read, int64_t count) {
    if (r_.at_end()) throw InputError(r_.path(), truncated(s, read, count));
  }

  // Before entry `read` of `count`: the file must go on, and not with the next keyword.
  void expect_entry(const MeditSection& s, int64_t read, int64_t count) {
    expect_more(s, read, count);
    const std::string& data = r_.contents();
    size_t start = r_.offset();
    if (!std::isalpha(static_cast<unsigned char>(data[start]))) return;
    size_t end = data.find_first_of(" \t\r\n", start);
    std::string_view word = std::string_view(data).substr(start, end - start);
    if (is_keyword(word))
      r_.fail(std::string("the ") + s.name + " section ends after " + std::to_string(read) +
              " of " + std::to_string(count) + " " + s.plural + " (found '" + std::string(word) + "')");
  }

  size_t capacity(int64_t count, int tokens_per_entry) const {
    size_t fit = max_text_entries(r_.contents().size() - r_.offset(), tokens_per_entry);
    return std::min(static_cast<size_t>(count), fit);
  }

  void read_vertices(const MeditSection& s) {
    if (content_.has_vertices) r_.fail("second Vertices section");
    content_.has_vertices = true;
    const int64_t n = read_count(s);
    content_.xyz.reserve(3 * capacity(n, 4));
    for (int64_t i = 0; i < n; ++i) {
      expect_entry(s, i, n);
      for (int k = 0; k < 3; ++k) {
        expect_more(s, i, n);
        content_.xyz.push_back(r_.real("a vertex coordinate"));
      }
      expect_more(s, i, n);
      r_.token("a vertex reference");
    }
  }

  void read_tets(const MeditSection& s) {
    if (content_.has_tets) r_.fail(std::string("second ") + s.name + " section");
    content_.has_tets = true;
    const int64_t n = read_count(s);
    content_.tets.reserve(4 * capacity(n, s.ints));
    auto fail = [this](const std::string& fault) { r_.fail(fault); };
    for (int64_t i = 0; i < n; ++i) {
      expect_entry(s, i, n);
      for (int k = 0; k < s.ints - 1; ++k) {
        expect_more(s, i, n);
        const int64_t index = r_.integer("a vertex index");
        if (k < 4) content_.tets.push_back(zero_based(index, fail));
      }
      expect_more(s, i, n);
      r_.token("a tetrahedron reference");
    }
    if (s.code == kGmfTetrahedraP2) content_.second_order_tets += n;
  }

  void skip_section(const MeditSection& s) {
    const int64_t n = read_count(s);
    const int tokens = s.ints + s.reals + (s.dimension_reals ? dim_ : 0);
    for (int64_t i = 0; i < n; ++i) {
      expect_entry(s, i, n);
      for (int k = 0; k < tokens; ++k) {
        expect_more(s, i, n);
        r_.token(s.singular);
      }
    }
    content_.count_skipped(s, n);
  }

  TextReader r_;
  int dim_ = 0;
  MeditContent content_;
};

// ---- binary .meshb (libMeshb / GmfOpenMesh) ----

// The first int32 of a .meshb file is 1, in the writer's byte order.
enum class ByteOrder { kNone, kNative, kSwapped };

ByteOrder meshb_byte_order(const std::string& data) {
  if (data.size() < 4) return ByteOrder::kNone;
  int32_t code;
  std::memcpy(&code, data.data(), 4);
  if (code == 1) return ByteOrder::kNative;
  if (code == 0x01000000) return ByteOrder::kSwapped;
  return ByteOrder::kNone;
}

class BinaryMeditReader {
 public:
  BinaryMeditReader(const std::string& path, const std::string& data, ByteOrder order)
      : path_(path), c_(path, data, 0), size_(data.size()) {
    c_.set_swap(order == ByteOrder::kSwapped);
  }

  MeditContent read() {
    read_header();
    while (c_.remaining() > 0) {
      const int32_t code = c_.read<int32_t>("a keyword code");
      if (code == kGmfEnd) break;
      const int64_t next = c_.integer(position_width_, "the next keyword's position");
      read_keyword(code, next);
    }
    return std::move(content_);
  }

 private:
  void read_header() {
    c_.read<int32_t>("the byte-order code");
    const int32_t version = c_.read<int32_t>("the version");
    if (version < 1 || version > 4)
      c_.fail("unsupported .meshb version " + std::to_string(version) + " (expected 1 to 4)");
    int_width_ = version == 4 ? 8 : 4;
    real_width_ = version == 1 ? 4 : 8;
    position_width_ = version >= 3 ? 8 : 4;
  }

  void read_keyword(int32_t code, int64_t next) {
    if (code == kGmfDimension) return read_dimension();
    const MeditSection* s = section_coded(code);
    if (s == nullptr) return jump(code, next);
    if (s->dimension_reals && dim_ == 0) c_.fail(std::string(s->name) + " section before Dimension");
    if (s->code == kGmfVertices) return read_vertices(*s);
    if (s->code == kGmfTetrahedra || s->code == kGmfTetrahedraP2) return read_tets(*s);
    skip_section(*s);
  }

  void read_dimension() {
    const int32_t dim = c_.read<int32_t>("the dimension");
    if (dim != 3)
      c_.fail("Dimension " + std::to_string(dim) + " is not supported: ballmap reads 3D tet meshes");
    dim_ = 3;
  }

  // Skips a keyword this reader does not know, to the position its header gives.
  void jump(int32_t code, int64_t next) {
    if (next <= static_cast<int64_t>(c_.offset()) || next > static_cast<int64_t>(size_))
      c_.fail("keyword " + std::to_string(code) + " gives an invalid next-keyword position " +
              std::to_string(next));
    c_.seek(static_cast<size_t>(next));
  }

  size_t entry_bytes(const MeditSection& s) const {
    const int reals = s.reals + (s.dimension_reals ? dim_ : 0);
    return static_cast<size_t>(s.ints * int_width_ + reals * real_width_);
  }

  // The section's count, checked against the bytes left so nothing absurd is allocated.
  int64_t read_count(const MeditSection& s) {
    const int64_t n = c_.integer(int_width_, "a section size");
    if (n < 0) c_.fail(std::string("negative ") + s.name + " count " + std::to_string(n));
    if (n > INT_MAX) c_.fail(std::string(s.name) + " count " + std::to_string(n) + " is too large");
    const size_t fit = c_.remaining() / entry_bytes(s);
    if (static_cast<size_t>(n) > fit)
      throw InputError(path_, truncated(s, static_cast<int64_t>(fit), n));
    return n;
  }

  double real() {
    return real_width_ == 4 ? c_.read<float>("a vertex coordinate")
                            : c_.read<double>("a vertex coordinate");
  }

  void read_vertices(const MeditSection& s) {
    if (content_.has_vertices) c_.fail("second Vertices section");
    content_.has_vertices = true;
    const int64_t n = read_count(s);
    content_.xyz.reserve(static_cast<size_t>(3 * n));
    for (int64_t i = 0; i < n; ++i) {
      for (int k = 0; k < 3; ++k) content_.xyz.push_back(real());
      c_.integer(int_width_, "a vertex reference");
    }
  }

  void read_tets(const MeditSection& s) {
    if (content_.has_tets) c_.fail(std::string("second ") + s.name + " section");
    content_.has_tets = true;
    const int64_t n = read_count(s);
    content_.tets.reserve(static_cast<size_t>(4 * n));
    auto fail = [this](const std::string& fault) { c_.fail(fault); };
    for (int64_t i = 0; i < n; ++i) {
      for (int k = 0; k < 4; ++k)
        content_.tets.push_back(zero_based(c_.integer(int_width_, "a vertex index"), fail));
      c_.skip(static_cast<size_t>((s.ints - 4) * int_width_), s.name);
    }
    if (s.code == kGmfTetrahedraP2) content_.second_order_tets += n;
  }

  void skip_section(const MeditSection& s) {
    const int64_t n = read_count(s);
    c_.skip(static_cast<size_t>(n) * entry_bytes(s), s.name);
    content_.count_skipped(s, n);
  }

  std::string path_;
  BinaryCursor c_;
  size_t size_;
  int int_width_ = 4;
  int real_width_ = 8;
  int position_width_ = 4;
  int dim_ = 0;
  MeditContent content_;
};

MeshFile to_mesh_file(const std::string& path, const MeditContent& content) {
  if (!content.has_vertices) throw InputError(path, "no Vertices section");
  if (!content.has_tets) {
    std::string fault = "no Tetrahedra section";
    if (content.triangles > 0)
      fault += ", only " + element_list({{"triangle", "triangles", content.triangles}}) +
               " (a surface mesh?)";
    throw InputError(path, fault);
  }
  MeshFile file;
  file.mesh = tet_mesh_from(content.xyz, content.tets);
  file.index_base = 1;
  const int64_t kept = file.mesh.num_tets();
  std::string note = dropped_note(content.dropped, kept);
  if (!note.empty()) file.notes.push_back(note);
  if (content.second_order_tets > 0)
    file.notes.push_back("kept the 4 corner vertices of " +
                         std::to_string(content.second_order_tets) + " second-order tetrahedra");
  return file;
}

bool has_meshb_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return ext == ".meshb";
}

}  // namespace

MeshFile read_medit(const std::string& path) {
  TextReader reader(path);
  const std::string& data = reader.contents();
  if (data.empty()) throw InputError(path, "file is empty");
  const ByteOrder order = meshb_byte_order(data);
  if (order != ByteOrder::kNone) return to_mesh_file(path, BinaryMeditReader(path, data, order).read());
  if (has_meshb_extension(path))
    throw InputError(path, "not a binary Medit mesh: the first 4 bytes are not the byte-order code 1");
  return to_mesh_file(path, AsciiMeditReader(std::move(reader)).read());
}

void write_medit(const std::string& path, const MeshFile& file) {
  const TetMesh& mesh = file.mesh;
  write_atomically(path, [&mesh](std::ostream& out) {
    std::string text = "MeshVersionFormatted 2\n\nDimension 3\n\nVertices\n";
    append_integer(text, mesh.V.rows());
    text += '\n';
    for (Eigen::Index i = 0; i < mesh.V.rows(); ++i) {
      for (int k = 0; k < 3; ++k) {
        append_real(text, mesh.V(i, k));
        text += ' ';
      }
      text += "0\n";
      flush_text(text, out);
    }
    text += "\nTetrahedra\n";
    append_integer(text, mesh.T.rows());
    text += '\n';
    for (Eigen::Index i = 0; i < mesh.T.rows(); ++i) {
      for (int k = 0; k < 4; ++k) {
        append_integer(text, static_cast<int64_t>(mesh.T(i, k)) + 1);
        text += ' ';
      }
      text += "0\n";
      flush_text(text, out);
    }
    text += "\nEnd\n";
    flush_text(text, out, true);
  });
}

}  // namespace ballmap::detail
