// SPDX-License-Identifier: GPL-3.0-or-later
#include <algorithm>
#include <climits>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "ballmap/core/error.h"
#include "ballmap/io/atomic_write.h"
#include "ballmap/io/text_reader.h"
#include "format_support.h"
#include "formats.h"

namespace ballmap::detail {

namespace {

// A Gmsh element type: its number in MSH files, its node count and its name.
struct GmshElementType {
  int type;
  int nodes;
  const char* singular;
  const char* plural;
};

constexpr GmshElementType kGmshTypes[] = {
    {1, 2, "line", "lines"},
    {2, 3, "triangle", "triangles"},
    {3, 4, "quadrangle", "quadrangles"},
    {4, 4, "tet", "tets"},
    {5, 8, "hexahedron", "hexahedra"},
    {6, 6, "prism", "prisms"},
    {7, 5, "pyramid", "pyramids"},
    {8, 3, "3-node line", "3-node lines"},
    {9, 6, "6-node triangle", "6-node triangles"},
    {10, 9, "9-node quadrangle", "9-node quadrangles"},
    {11, 10, "10-node tet", "10-node tets"},
    {12, 27, "27-node hexahedron", "27-node hexahedra"},
    {13, 18, "18-node prism", "18-node prisms"},
    {14, 14, "14-node pyramid", "14-node pyramids"},
    {15, 1, "point", "points"},
    {16, 8, "8-node quadrangle", "8-node quadrangles"},
    {17, 20, "20-node hexahedron", "20-node hexahedra"},
    {18, 15, "15-node prism", "15-node prisms"},
    {19, 13, "13-node pyramid", "13-node pyramids"},
    {20, 9, "9-node triangle", "9-node triangles"},
    {21, 10, "10-node triangle", "10-node triangles"},
    {22, 12, "12-node triangle", "12-node triangles"},
    {23, 15, "15-node triangle", "15-node triangles"},
    {24, 15, "15-node triangle", "15-node triangles"},
    {25, 21, "21-node triangle", "21-node triangles"},
    {26, 4, "4-node line", "4-node lines"},
    {27, 5, "5-node line", "5-node lines"},
    {28, 6, "6-node line", "6-node lines"},
    {29, 20, "20-node tet", "20-node tets"},
    {30, 35, "35-node tet", "35-node tets"},
    {31, 56, "56-node tet", "56-node tets"},
    {92, 64, "64-node hexahedron", "64-node hexahedra"},
    {93, 125, "125-node hexahedron", "125-node hexahedra"},
};

constexpr int kTet4 = 4;

const GmshElementType* element_type(int64_t type) {
  for (const GmshElementType& t : kGmshTypes)
    if (t.type == type) return &t;
  return nullptr;
}

// Tets of any order: Gmsh lists the 4 corner nodes first.
bool is_tet(const GmshElementType& t) {
  return t.type == 4 || t.type == 11 || (t.type >= 29 && t.type <= 31);
}

std::string unknown_type(int64_t type) {
  return "unknown Gmsh element type " + std::to_string(type);
}

// Maps node tags to zero-based rows; arithmetic when the tags are consecutive.
class NodeIndex {
 public:
  NodeIndex(const std::string& path, const std::vector<int64_t>& tags) : size_(tags.size()) {
    bool consecutive = true;
    for (size_t i = 0; i < tags.size() && consecutive; ++i)
      consecutive = tags[i] == tags[0] + static_cast<int64_t>(i);
    if (consecutive) {
      first_ = tags.empty() ? 0 : tags[0];
      return;
    }
    hashed_ = true;
    rows_.reserve(tags.size());
    for (size_t i = 0; i < tags.size(); ++i)
      if (!rows_.emplace(tags[i], static_cast<int>(i)).second)
        throw InputError(path, "node tag " + std::to_string(tags[i]) + " appears twice in $Nodes");
  }

  // The row of `tag`, or -1 when no node has it.
  int row(int64_t tag) const {
    if (!hashed_) {
      const int64_t d = tag - first_;
      return d >= 0 && d < static_cast<int64_t>(size_) ? static_cast<int>(d) : -1;
    }
    auto it = rows_.find(tag);
    return it == rows_.end() ? -1 : it->second;
  }

 private:
  size_t size_;
  bool hashed_ = false;
  int64_t first_ = 0;
  std::unordered_map<int64_t, int> rows_;
};

class GmshReader {
 public:
  explicit GmshReader(const std::string& path) : r_(path) {}

  MeshFile read() {
    read_format();
    while (!r_.at_end()) {
      std::string_view section = r_.token("a section name");
      if (section == "$Nodes") {
        read_nodes();
      } else if (section == "$Elements") {
        read_elements();
      } else if (section.size() > 1 && section[0] == '$') {
        skip_section(section);
      } else {
        r_.fail("expected a section name such as $Nodes, found '" + quoted_token(section) + "'");
      }
    }
    return to_mesh_file();
  }

 private:
  // ---- $MeshFormat and section framing ----

  void read_format() {
    if (r_.at_end()) throw InputError(r_.path(), "file is empty");
    std::string_view first = r_.token("$MeshFormat");
    if (first != "$MeshFormat")
      throw InputError(r_.path(),
                       "not a Gmsh mesh: expected $MeshFormat, found " + describe_token(first));
    std::string version(r_.token("the MSH version"));
    if (version == "4.1") {
      version_ = 41;
    } else if (version == "2" || version == "2.0" || version == "2.1" || version == "2.2") {
      version_ = 22;
    } else {
      r_.fail("unsupported MSH version " + quoted_token(version) +
              " (ballmap reads 2.2 and 4.1; re-save with gmsh -format msh41)");
    }
    const int64_t file_type = r_.integer("the file type");
    if (file_type != 0 && file_type != 1)
      r_.fail("file type " + std::to_string(file_type) + " is neither 0 (ASCII) nor 1 (binary)");
    binary_ = file_type == 1;
    const int64_t data_size = r_.integer("the data size");
    if (binary_) read_binary_marker(data_size);
    expect_token("$EndMeshFormat");
  }

  // Binary files give the data size (sizeof(double) in 2.2, sizeof(size_t) in 4.1) and the
  // integer 1 in the writer's byte order.
  void read_binary_marker(int64_t data_size) {
    if (version_ == 22 && data_size != 8)
      r_.fail("binary MSH 2.2 data size " + std::to_string(data_size) + " is not 8");
    if (version_ == 41 && data_size != 4 && data_size != 8)
      r_.fail("binary MSH 4.1 data size " + std::to_string(data_size) + " is neither 4 nor 8");
    size_width_ = static_cast<int>(data_size);
    r_.rest_of_line();
    BinaryCursor c = cursor();
    const int32_t one = c.read<int32_t>("the endianness marker");
    if (one == 0x01000000) {
      swap_ = true;
    } else if (one != 1) {
      c.fail("the endianness marker is " + std::to_string(one) + ", not 1");
    }
    resume_text(c);
  }

  void expect_token(const char* expected) {
    std::string_view tok = r_.token(expected);
    if (tok != expected) r_.fail(std::string("expected ") + expected + ", found '" + quoted_token(tok) + "'");
  }

  // Skips a section this reader does not use, up to its $End marker.
  void skip_section(std::string_view section) {
    const std::string end = "$End" + std::string(section.substr(1));
    const std::string& data = r_.contents();
    const size_t found = data.find(end, r_.offset());
    if (found == std::string::npos)
      r_.fail("section " + quoted_token(section) + " is not closed by " + quoted_token(end));
    skip_to(found + end.size());
  }

  void skip_to(size_t offset) {
    const std::string& data = r_.contents();
    const auto newlines = std::count(data.begin() + static_cast<std::ptrdiff_t>(r_.offset()),
                                     data.begin() + static_cast<std::ptrdiff_t>(offset), '\n');
    r_.seek(offset, r_.line() + static_cast<int>(newlines));
  }

  BinaryCursor cursor() const {
    BinaryCursor c(r_.path(), r_.contents(), r_.offset());
    c.set_swap(swap_);
    return c;
  }

  // Back to text after a binary block (line numbers keep counting the newline bytes).
  void resume_text(const BinaryCursor& c) { skip_to(c.offset()); }

  // A count from a text header, checked to be usable as a row count.
  int64_t text_count(const char* what) {
    const int64_t n = r_.integer(what);
    if (n < 0) r_.fail(std::string("negative ") + what + " " + std::to_string(n));
    if (n > INT_MAX) r_.fail(std::string(what) + " " + std::to_string(n) + " is too large");
    return n;
  }

  int64_t binary_count(BinaryCursor& c, int width, const char* what) {
    const int64_t n = c.integer(width, what);
    if (n < 0 || n > INT_MAX) c.fail(std::string(what) + " " + std::to_string(n) + " is out of range");
    return n;
  }

  // Fails unless `n` entries of `bytes_each` bytes fit in what is left of the file.
  static void require_room(BinaryCursor& c, int64_t n, size_t bytes_each, const char* section) {
    if (static_cast<size_t>(n) > c.remaining() / bytes_each)
      c.fail(std::string("file ends inside ") + section + ": " + std::to_string(n) +
             " entries announced, room for " + std::to_string(c.remaining() / bytes_each));
  }

  size_t text_capacity(int64_t n, int tokens_each) const {
    return std::min(static_cast<size_t>(n),
                    max_text_entries(r_.contents().size() - r_.offset(), tokens_each));
  }

  // ---- $Nodes ----

  void read_nodes() {
    if (has_nodes_) r_.fail("second $Nodes section");
    has_nodes_ = true;
    if (version_ == 22) {
      binary_ ? nodes22_binary() : nodes22_ascii();
    } else {
      binary_ ? nodes41_binary() : nodes41_ascii();
    }
    expect_token("$EndNodes");
  }

  void reserve_nodes(size_t n) {
    tags_.reserve(n);
    xyz_.reserve(3 * n);
  }

  void nodes22_ascii() {
    const int64_t n = text_count("number of nodes");
    reserve_nodes(text_capacity(n, 4));
    for (int64_t i = 0; i < n; ++i) {
      tags_.push_back(r_.integer("a node tag"));
      for (int k = 0; k < 3; ++k) xyz_.push_back(r_.real("a node coordinate"));
    }
  }

  void nodes22_binary() {
    const int64_t n = text_count("number of nodes");
    r_.rest_of_line();
    BinaryCursor c = cursor();
    require_room(c, n, 4 + 3 * 8, "$Nodes");
    reserve_nodes(static_cast<size_t>(n));
    for (int64_t i = 0; i < n; ++i) {
      tags_.push_back(c.read<int32_t>("a node tag"));
      for (int k = 0; k < 3; ++k) xyz_.push_back(c.read<double>("a node coordinate"));
    }
    resume_text(c);
  }

  // Fails unless a block of `n` more nodes stays within the header's total.
  template <class Fail>
  void check_node_block(int64_t n, int64_t total, int64_t dim, Fail&& fail) const {
    if (dim < 0 || dim > 3) fail("node block of entity dimension " + std::to_string(dim));
    if (n < 0 || n > total - static_cast<int64_t>(tags_.size()))
      fail("node blocks hold more than the " + std::to_string(total) +
           " nodes the $Nodes header announces");
  }

  void nodes41_ascii() {
    const int64_t blocks = text_count("number of node blocks");
    const int64_t total = text_count("number of nodes");
    r_.integer("the minimum node tag");
    r_.integer("the maximum node tag");
    reserve_nodes(text_capacity(total, 4));
    auto fail = [this](const std::string& fault) { r_.fail(fault); };
    for (int64_t b = 0; b < blocks; ++b) {
      const int64_t dim = r_.integer("an entity dimension");
      r_.integer("an entity tag");
      const int64_t parametric = r_.integer("the parametric flag");
      const int64_t n = r_.integer("a node block size");
      check_node_block(n, total, dim, fail);
      for (int64_t i = 0; i < n; ++i) tags_.push_back(r_.integer("a node tag"));
      const int64_t extra = parametric != 0 ? dim : 0;
      for (int64_t i = 0; i < n; ++i) {
        for (int k = 0; k < 3; ++k) xyz_.push_back(r_.real("a node coordinate"));
        for (int64_t k = 0; k < extra; ++k) r_.real("a parametric coordinate");
      }
    }
  }

  void nodes41_binary() {
    r_.rest_of_line();
    BinaryCursor c = cursor();
    const int64_t blocks = binary_count(c, size_width_, "number of node blocks");
    const int64_t total = binary_count(c, size_width_, "number of nodes");
    c.integer(size_width_, "the minimum node tag");
    c.integer(size_width_, "the maximum node tag");
    require_room(c, total, static_cast<size_t>(size_width_) + 3 * 8, "$Nodes");
    reserve_nodes(static_cast<size_t>(total));
    auto fail = [&c](const std::string& fault) { c.fail(fault); };
    for (int64_t b = 0; b < blocks; ++b) {
      const int32_t dim = c.read<int32_t>("an entity dimension");
      c.read<int32_t>("an entity tag");
      const int32_t parametric = c.read<int32_t>("the parametric flag");
      const int64_t n = c.integer(size_width_, "a node block size");
      check_node_block(n, total, dim, fail);
      for (int64_t i = 0; i < n; ++i) tags_.push_back(c.integer(size_width_, "a node tag"));
      const int extra = parametric != 0 ? dim : 0;
      for (int64_t i = 0; i < n; ++i) {
        for (int k = 0; k < 3; ++k) xyz_.push_back(c.read<double>("a node coordinate"));
        c.skip(static_cast<size_t>(extra) * 8, "$Nodes");
      }
    }
    resume_text(c);
  }

  // ---- $Elements ----

  void read_elements() {
    if (has_elements_) r_.fail("second $Elements section");
    has_elements_ = true;
    if (version_ == 22) {
      binary_ ? elements22_binary() : elements22_ascii();
    } else {
      binary_ ? elements41_binary() : elements41_ascii();
    }
    expect_token("$EndElements");
  }

  // Keeps the corner nodes of a tet of any order; counts any other element as dropped.
  void add_element(int64_t tag, const GmshElementType& t, const int64_t* nodes) {
    if (!is_tet(t)) {
      ++dropped_[t.type];
      return;
    }
    tet_tags_.push_back(tag);
    tet_nodes_.insert(tet_nodes_.end(), nodes, nodes + 4);
    if (t.type != kTet4) ++high_order_tets_[t.type];
  }

  void elements22_ascii() {
    const int64_t n = text_count("number of elements");
    tet_nodes_.reserve(4 * text_capacity(n, 7));
    std::vector<int64_t> nodes;
    for (int64_t i = 0; i < n; ++i) {
      const int64_t tag = r_.integer("an element tag");
      const int64_t type = r_.integer("an element type");
      const GmshElementType* t = element_type(type);
      if (t == nullptr) r_.fail(unknown_type(type));
      const int64_t tags = r_.integer("the number of element tags");
      if (tags < 0) r_.fail("negative number of element tags " + std::to_string(tags));
      for (int64_t k = 0; k < tags; ++k) r_.integer("an element tag");
      nodes.resize(static_cast<size_t>(t->nodes));
      for (int64_t& node : nodes) node = r_.integer("a node tag");
      add_element(tag, *t, nodes.data());
    }
  }

  void elements22_binary() {
    const int64_t n = text_count("number of elements");
    r_.rest_of_line();
    BinaryCursor c = cursor();
    std::vector<int64_t> nodes;
    for (int64_t done = 0; done < n;) {
      const int32_t type = c.read<int32_t>("an element type");
      const int32_t count = c.read<int32_t>("an element block size");
      const int32_t tags = c.read<int32_t>("the number of element tags");
      const GmshElementType* t = element_type(type);
      if (t == nullptr) c.fail(unknown_type(type));
      if (count <= 0 || count > n - done)
        c.fail("element block of " + std::to_string(count) + " elements does not fit the " +
               std::to_string(n) + " elements announced");
      if (tags < 0) c.fail("negative number of element tags " + std::to_string(tags));
      require_room(c, count, 4 * (1 + static_cast<size_t>(tags) + static_cast<size_t>(t->nodes)),
                   "$Elements");
      nodes.resize(static_cast<size_t>(t->nodes));
      for (int32_t e = 0; e < count; ++e) {
        const int64_t tag = c.read<int32_t>("an element tag");
        c.skip(4 * static_cast<size_t>(tags), "$Elements");
        for (int64_t& node : nodes) node = c.read<int32_t>("a node tag");
        add_element(tag, *t, nodes.data());
      }
      done += count;
    }
    resume_text(c);
  }

  void elements41_ascii() {
    const int64_t blocks = text_count("number of element blocks");
    const int64_t total = text_count("number of elements");
    r_.integer("the minimum element tag");
    r_.integer("the maximum element tag");
    tet_nodes_.reserve(4 * text_capacity(total, 5));
    std::vector<int64_t> nodes;
    int64_t done = 0;
    for (int64_t b = 0; b < blocks; ++b) {
      r_.integer("an entity dimension");
      r_.integer("an entity tag");
      const int64_t type = r_.integer("an element type");
      const int64_t n = r_.integer("an element block size");
      const GmshElementType* t = element_type(type);
      if (t == nullptr) r_.fail(unknown_type(type));
      if (n < 0 || n > total - done)
        r_.fail("element blocks hold more than the " + std::to_string(total) +
                " elements the $Elements header announces");
      nodes.resize(static_cast<size_t>(t->nodes));
      for (int64_t e = 0; e < n; ++e) {
        const int64_t tag = r_.integer("an element tag");
        for (int64_t& node : nodes) node = r_.integer("a node tag");
        add_element(tag, *t, nodes.data());
      }
      done += n;
    }
  }

  void elements41_binary() {
    r_.rest_of_line();
    BinaryCursor c = cursor();
    const int64_t blocks = binary_count(c, size_width_, "number of element blocks");
    const int64_t total = binary_count(c, size_width_, "number of elements");
    c.integer(size_width_, "the minimum element tag");
    c.integer(size_width_, "the maximum element tag");
    std::vector<int64_t> nodes;
    int64_t done = 0;
    for (int64_t b = 0; b < blocks; ++b) {
      c.read<int32_t>("an entity dimension");
      c.read<int32_t>("an entity tag");
      const int32_t type = c.read<int32_t>("an element type");
      const int64_t n = c.integer(size_width_, "an element block size");
      const GmshElementType* t = element_type(type);
      if (t == nullptr) c.fail(unknown_type(type));
      if (n < 0 || n > total - done)
        c.fail("element blocks hold more than the " + std::to_string(total) +
               " elements the $Elements header announces");
      require_room(c, n, static_cast<size_t>(size_width_) * (1 + static_cast<size_t>(t->nodes)),
                   "$Elements");
      nodes.resize(static_cast<size_t>(t->nodes));
      for (int64_t e = 0; e < n; ++e) {
        const int64_t tag = c.integer(size_width_, "an element tag");
        for (int64_t& node : nodes) node = c.integer(size_width_, "a node tag");
        add_element(tag, *t, nodes.data());
      }
      done += n;
    }
    resume_text(c);
  }

  // ---- result ----

  std::vector<DroppedElements> dropped_elements() const {
    std::vector<DroppedElements> list;
    for (const auto& [type, n] : dropped_) {
      const GmshElementType* t = element_type(type);
      count_elements(list, t->singular, t->plural, n);
    }
    return list;
  }

  std::vector<int> tet_rows() const {
    const NodeIndex index(r_.path(), tags_);
    std::vector<int> rows(tet_nodes_.size());
    for (size_t i = 0; i < tet_nodes_.size(); ++i) {
      rows[i] = index.row(tet_nodes_[i]);
      if (rows[i] < 0)
        throw InputError(r_.path(), "element " + std::to_string(tet_tags_[i / 4]) +
                                        " refers to node " + std::to_string(tet_nodes_[i]) +
                                        ", which $Nodes does not define");
    }
    return rows;
  }

  MeshFile to_mesh_file() const {
    if (!has_nodes_) throw InputError(r_.path(), "no $Nodes section");
    if (!has_elements_) throw InputError(r_.path(), "no $Elements section");
    const std::vector<DroppedElements> dropped = dropped_elements();
    if (tet_tags_.empty()) {
      const std::string list = element_list(dropped);
      throw InputError(r_.path(), "no tetrahedra in $Elements" + (list.empty() ? "" : ", only " + list));
    }
    MeshFile file;
    file.mesh = tet_mesh_from(xyz_, tet_rows());
    file.index_base = 1;
    const std::string note = dropped_note(dropped, file.mesh.num_tets());
    if (!note.empty()) file.notes.push_back(note);
    for (const auto& [type, n] : high_order_tets_)
      file.notes.push_back("kept the 4 corner nodes of " + std::to_string(n) + " " +
                           (n == 1 ? element_type(type)->singular : element_type(type)->plural) +
                           " (type " + std::to_string(type) + ")");
    return file;
  }

  TextReader r_;
  int version_ = 0;  // 22 or 41
  bool binary_ = false;
  bool swap_ = false;
  int size_width_ = 8;  // bytes of a size_t in binary 4.1
  bool has_nodes_ = false;
  bool has_elements_ = false;
  std::vector<int64_t> tags_;  // node tags, in file order
  std::vector<double> xyz_;    // node coordinates, 3 per node
  std::vector<int64_t> tet_tags_;
  std::vector<int64_t> tet_nodes_;           // 4 node tags per kept tet
  std::map<int, int64_t> dropped_;           // element type -> count
  std::map<int, int64_t> high_order_tets_;   // tet type other than 4 -> count
};

void append_line(std::string& text, std::initializer_list<int64_t> values) {
  for (int64_t v : values) {
    append_integer(text, v);
    text += ' ';
  }
  text.back() = '\n';
}

}  // namespace

MeshFile read_gmsh(const std::string& path) { return GmshReader(path).read(); }

void write_gmsh41(const std::string& path, const MeshFile& file) {
  const TetMesh& mesh = file.mesh;
  write_atomically(path, [&mesh](std::ostream& out) {
    const int64_t n = mesh.V.rows();
    const int64_t m = mesh.T.rows();
    std::string text = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Entities\n0 0 0 1\n1 ";
    Eigen::RowVector3d lo = Eigen::RowVector3d::Zero();
    Eigen::RowVector3d hi = lo;
    if (n > 0) {
      lo = mesh.V.colwise().minCoeff();
      hi = mesh.V.colwise().maxCoeff();
    }
    for (double v : {lo.x(), lo.y(), lo.z(), hi.x(), hi.y(), hi.z()}) {
      append_real(text, v);
      text += ' ';
    }
    text += "0 0\n$EndEntities\n$Nodes\n";
    append_line(text, {1, n, n > 0 ? 1 : 0, n});
    append_line(text, {3, 1, 0, n});
    for (int64_t i = 1; i <= n; ++i) {
      append_line(text, {i});
      flush_text(text, out);
    }
    for (Eigen::Index i = 0; i < n; ++i) {
      for (int k = 0; k < 3; ++k) {
        append_real(text, mesh.V(i, k));
        text += k < 2 ? ' ' : '\n';
      }
      flush_text(text, out);
    }
    text += "$EndNodes\n$Elements\n";
    append_line(text, {1, m, m > 0 ? 1 : 0, m});
    append_line(text, {3, 1, kTet4, m});
    for (Eigen::Index i = 0; i < m; ++i) {
      append_line(text, {i + 1, int64_t{mesh.T(i, 0)} + 1, int64_t{mesh.T(i, 1)} + 1,
                         int64_t{mesh.T(i, 2)} + 1, int64_t{mesh.T(i, 3)} + 1});
      flush_text(text, out);
    }
    text += "$EndElements\n";
    flush_text(text, out, true);
  });
}

}  // namespace ballmap::detail
