// SPDX-License-Identifier: GPL-3.0-or-later
#include <algorithm>
#include <climits>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "ballmap/core/error.h"
#include "ballmap/io/text_reader.h"
#include "format_support.h"
#include "formats.h"

namespace ballmap::detail {

namespace {

TextReader open_tetgen_file(const std::string& path) {
  TextReader r(path);
  r.set_hash_comments(true);
  if (r.at_end()) throw InputError(path, "file is empty");
  return r;
}

int64_t read_count(TextReader& r, const char* what) {
  const int64_t n = r.integer(what);
  if (n < 0) r.fail(std::string("negative ") + what + " " + std::to_string(n));
  if (n > INT_MAX) r.fail(std::string(what) + " " + std::to_string(n) + " is too large");
  return n;
}

// Before each token of entry `read` of `count`: the file must not end there.
void expect_more(TextReader& r, const char* list, int64_t read, int64_t count, const char* plural) {
  if (r.at_end())
    throw InputError(r.path(), std::string("file ends inside the ") + list + ": read " +
                                   std::to_string(read) + " of " + std::to_string(count) + " " +
                                   plural);
}

size_t capacity(const TextReader& r, int64_t count, int64_t tokens_each) {
  return std::min(static_cast<size_t>(count),
                  max_text_entries(r.contents().size() - r.offset(), tokens_each));
}

struct TetgenNodes {
  std::vector<double> xyz;
  int base = 0;  // the first node's index: 0 or 1
};

// .node: "n dim nattr nbmark", then "index x y z attributes... [marker]" per node.
TetgenNodes read_node_file(const std::string& path) {
  TextReader r = open_tetgen_file(path);
  const int64_t n = read_count(r, "number of nodes");
  const int64_t dim = r.integer("the dimension");
  if (dim != 3)
    r.fail("dimension " + std::to_string(dim) + " is not supported: ballmap reads 3D tet meshes");
  const int64_t attributes = read_count(r, "number of node attributes");
  const int64_t markers = r.integer("the number of boundary markers");
  if (markers != 0 && markers != 1)
    r.fail("the number of boundary markers is " + std::to_string(markers) + ", not 0 or 1");
  TetgenNodes nodes;
  nodes.xyz.reserve(3 * capacity(r, n, 4 + attributes + markers));
  for (int64_t i = 0; i < n; ++i) {
    expect_more(r, "node list", i, n, "nodes");
    const int64_t index = r.integer("a node index");
    if (i == 0 && index != 0 && index != 1)
      r.fail("the first node index is " + std::to_string(index) + "; TetGen numbers from 0 or 1");
    if (i == 0) nodes.base = static_cast<int>(index);
    if (index != nodes.base + i)
      r.fail("node index " + std::to_string(index) + ", expected " +
             std::to_string(nodes.base + i) + " (TetGen numbers nodes consecutively)");
    for (int k = 0; k < 3; ++k) {
      expect_more(r, "node list", i, n, "nodes");
      nodes.xyz.push_back(r.real("a node coordinate"));
    }
    for (int64_t k = 0; k < attributes + markers; ++k) {
      expect_more(r, "node list", i, n, "nodes");
      r.token("a node attribute or marker");
    }
  }
  return nodes;
}

struct TetgenTets {
  std::vector<int> corners;  // 4 zero-based node indices per tet
  int64_t nodes_per_tet = 4;
};

// .ele: "m nodes_per_tet nattr", then "index n1 ... n4 [n5 ... n10] attributes..." per tet.
TetgenTets read_ele_file(const std::string& path, int base) {
  TextReader r = open_tetgen_file(path);
  const int64_t m = read_count(r, "number of tets");
  TetgenTets tets;
  tets.nodes_per_tet = r.integer("the number of nodes per tet");
  if (tets.nodes_per_tet != 4 && tets.nodes_per_tet != 10)
    r.fail(std::to_string(tets.nodes_per_tet) + " nodes per tet; TetGen writes 4 or 10");
  const int64_t attributes = read_count(r, "number of tet attributes");
  tets.corners.reserve(4 * capacity(r, m, 1 + tets.nodes_per_tet + attributes));
  for (int64_t i = 0; i < m; ++i) {
    expect_more(r, "tet list", i, m, "tets");
    r.integer("a tet index");
    for (int64_t k = 0; k < tets.nodes_per_tet; ++k) {
      expect_more(r, "tet list", i, m, "tets");
      const int64_t index = r.integer("a node index") - base;
      if (index < INT_MIN || index > INT_MAX)
        r.fail("node index " + std::to_string(index + base) + " does not fit in a 32-bit integer");
      if (k < 4) tets.corners.push_back(static_cast<int>(index));
    }
    for (int64_t k = 0; k < attributes; ++k) {
      expect_more(r, "tet list", i, m, "tets");
      r.token("a tet attribute");
    }
  }
  return tets;
}

std::string with_extension(const std::string& path, const char* extension) {
  return std::filesystem::path(path).replace_extension(extension).string();
}

void require_companion(const std::string& given, const std::string& companion) {
  if (!std::filesystem::exists(companion))
    throw InputError(given, "TetGen companion file '" + companion +
                                "' not found (a TetGen mesh is a .node and an .ele file)");
}

}  // namespace

MeshFile read_tetgen(const std::string& path) {
  const std::string node_path = with_extension(path, ".node");
  const std::string ele_path = with_extension(path, ".ele");
  require_companion(path, path == ele_path ? node_path : ele_path);
  const TetgenNodes nodes = read_node_file(node_path);
  const TetgenTets tets = read_ele_file(ele_path, nodes.base);
  MeshFile file;
  file.mesh = tet_mesh_from(nodes.xyz, tets.corners);
  file.index_base = nodes.base;
  if (tets.nodes_per_tet == 10)
    file.notes.push_back("kept the 4 corner nodes of " + std::to_string(file.mesh.num_tets()) +
                         " 10-node tets");
  return file;
}

}  // namespace ballmap::detail
