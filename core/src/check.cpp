// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/core/check.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <sstream>

#include "ballmap/core/boundary.h"
#include "ballmap/core/error.h"
#include "ballmap/core/orientation.h"
#include "ballmap/core/topology.h"
#include "ballmap/core/union_find.h"

namespace ballmap {

namespace {

// Formats elements in messages with the file's own numbering, also after unreferenced
// vertices have been dropped (original_vertex maps current to file indices).
class Namer {
 public:
  explicit Namer(int base) : base_(base) {}
  std::string tet(int t) const { return "tet " + std::to_string(t + base_); }
  std::string vertex(int v) const { return "vertex " + index(v); }
  std::string index(int v) const {
    const bool mapped = !original_vertex.empty() && v >= 0 && v < static_cast<int>(original_vertex.size());
    return std::to_string((mapped ? original_vertex[v] : v) + base_);
  }
  std::vector<int> original_vertex;  // empty: identity
  template <size_t N>
  std::string tuple(const std::array<int, N>& v) const {
    std::string s = "(";
    for (size_t i = 0; i < N; ++i) s += (i ? ", " : "") + index(v[i]);
    return s + ")";
  }

 private:
  int base_;
};

std::string format_point(const RowMatrixX3d& V, int v) {
  std::ostringstream s;
  s.precision(17);
  s << "(" << V(v, 0) << ", " << V(v, 1) << ", " << V(v, 2) << ")";
  return s.str();
}

void check_finite(const TetMesh& mesh, const Namer& name, const std::string& file) {
  for (int v = 0; v < mesh.num_vertices(); ++v)
    for (int c = 0; c < 3; ++c)
      if (!std::isfinite(mesh.V(v, c)))
        throw InputError(file, name.vertex(v) + " has a non-finite coordinate " + format_point(mesh.V, v));
}

void check_indices(const TetMesh& mesh, const Namer& name, const std::string& file) {
  const int n = mesh.num_vertices();
  for (int t = 0; t < mesh.num_tets(); ++t)
    for (int k = 0; k < 4; ++k) {
      const int v = mesh.T(t, k);
      if (v < 0 || v >= n)
        throw InputError(file, name.tet(t) + " refers to vertex " + name.index(v) + ", out of range: vertices are " +
                                   name.index(0) + ".." + name.index(n - 1));
    }
  for (int t = 0; t < mesh.num_tets(); ++t)
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j)
        if (mesh.T(t, i) == mesh.T(t, j))
          throw InputError(file, name.tet(t) + " uses " + name.vertex(mesh.T(t, i)) + " twice (a zero-volume tet)");
}

void check_duplicate_tets(const TetMesh& mesh, const Namer& name, const std::string& file) {
  std::vector<std::pair<std::array<int, 4>, int>> keys(mesh.num_tets());
  for (int t = 0; t < mesh.num_tets(); ++t) {
    std::array<int, 4> k = {mesh.T(t, 0), mesh.T(t, 1), mesh.T(t, 2), mesh.T(t, 3)};
    std::sort(k.begin(), k.end());
    keys[t] = {k, t};
  }
  std::sort(keys.begin(), keys.end());
  for (size_t i = 1; i < keys.size(); ++i)
    if (keys[i].first == keys[i - 1].first)
      throw InputError(file, name.tet(keys[i - 1].second) + " and " + name.tet(keys[i].second) +
                                 " have the same four vertices (duplicate tet)");
}

// Drops vertices no tet uses; fills result.kept_vertices.
void drop_unreferenced(TetMesh& mesh, const Namer& name, CheckResult& result) {
  std::vector<char> used(mesh.num_vertices(), 0);
  for (int i = 0; i < mesh.T.size(); ++i) used[mesh.T.data()[i]] = 1;
  std::vector<int> new_index(mesh.num_vertices(), -1);
  result.kept_vertices.clear();
  for (int v = 0; v < mesh.num_vertices(); ++v)
    if (used[v]) {
      new_index[v] = static_cast<int>(result.kept_vertices.size());
      result.kept_vertices.push_back(v);
    }
  const int dropped = mesh.num_vertices() - static_cast<int>(result.kept_vertices.size());
  if (dropped == 0) return;
  const int first = static_cast<int>(std::find(used.begin(), used.end(), 0) - used.begin());
  result.warnings.push_back("dropped " + std::to_string(dropped) + " vertices that no tet uses (e.g. " +
                            name.vertex(first) + ")");
  RowMatrixX3d V(result.kept_vertices.size(), 3);
  for (int v = 0; v < V.rows(); ++v) V.row(v) = mesh.V.row(result.kept_vertices[v]);
  mesh.V = std::move(V);
  for (int i = 0; i < mesh.T.size(); ++i) mesh.T.data()[i] = new_index[mesh.T.data()[i]];
}

// Exact orientation of every tet; reorients a mesh whose tets are all negative.
void check_orientation(TetMesh& mesh, const Namer& name, const std::string& file, CheckResult& result) {
  int negative = 0, zero = 0, first_negative = -1, first_zero = -1;
  for (int t = 0; t < mesh.num_tets(); ++t) {
    const int s = orient3d(mesh.V.row(mesh.T(t, 0)), mesh.V.row(mesh.T(t, 1)), mesh.V.row(mesh.T(t, 2)),
                           mesh.V.row(mesh.T(t, 3)));
    if (s == 0 && zero++ == 0) first_zero = t;
    if (s < 0 && negative++ == 0) first_negative = t;
  }
  if (zero > 0)
    throw InputError(file, std::to_string(zero) + " tets have zero volume (four coplanar vertices), e.g. " +
                               name.tet(first_zero));
  if (negative == mesh.num_tets()) {
    mesh.T.col(1).swap(mesh.T.col(2));
    result.reoriented = true;
    result.warnings.push_back("all " + std::to_string(negative) +
                              " tets were negatively oriented; reoriented them (swapped their 2nd and 3rd vertices)");
  } else if (negative > 0) {
    throw InputError(file, std::to_string(negative) + " of " + std::to_string(mesh.num_tets()) +
                               " tets are negatively oriented (inverted), e.g. " + name.tet(first_negative));
  }
}

void check_coincident_vertices(const TetMesh& mesh, const Namer& name, const std::string& file) {
  std::vector<int> order(mesh.num_vertices());
  std::iota(order.begin(), order.end(), 0);
  auto less = [&](int a, int b) {
    for (int c = 0; c < 3; ++c)
      if (mesh.V(a, c) != mesh.V(b, c)) return mesh.V(a, c) < mesh.V(b, c);
    return a < b;
  };
  std::sort(order.begin(), order.end(), less);
  for (size_t i = 1; i < order.size(); ++i)
    if (mesh.V.row(order[i]) == mesh.V.row(order[i - 1]))
      throw InputError(file, name.vertex(std::min(order[i - 1], order[i])) + " and " +
                                 name.vertex(std::max(order[i - 1], order[i])) + " have the same coordinates " +
                                 format_point(mesh.V, order[i]));
}

void check_connected(const TetMesh& mesh, const Namer& name, const std::string& file) {
  UnionFind uf(mesh.num_vertices());
  for (int t = 0; t < mesh.num_tets(); ++t)
    for (int k = 1; k < 4; ++k) uf.unite(mesh.T(t, 0), mesh.T(t, k));
  if (uf.components() == 1) return;
  const int root = uf.find(mesh.T(0, 0));
  int other = 0;
  while (uf.find(mesh.T(other, 0)) == root) ++other;
  throw InputError(file, "the solid has " + std::to_string(uf.components()) + " connected components, not one (" +
                             name.tet(0) + " and " + name.tet(other) + " are in different components)");
}

// Parity of the permutation that sorts (a, b, c): orientation class of an oriented triangle.
bool odd_order(int a, int b, int c) { return ((a > b) + (a > c) + (b > c)) % 2 == 1; }

// Each triangle in at most two tets, and two tets sharing one lie on opposite sides.
// Returns the number of distinct triangles.
int check_triangles(const TetMesh& mesh, const Namer& name, const std::string& file) {
  const std::vector<TetFace> faces = sorted_tet_faces(mesh.T);
  int triangles = 0;
  for (size_t i = 0; i < faces.size();) {
    size_t j = i + 1;
    while (j < faces.size() && faces[j].key == faces[i].key) ++j;
    ++triangles;
    if (j - i > 2)
      throw InputError(file, "triangle " + name.tuple(faces[i].key) + " is shared by " + std::to_string(j - i) +
                                 " tets (e.g. " + name.tet(faces[i].tet) + ", " + name.tet(faces[i + 1].tet) +
                                 ", " + name.tet(faces[i + 2].tet) + "); a triangle can bound at most two");
    if (j - i == 2) {
      bool parity[2];
      for (int s = 0; s < 2; ++s) {
        const TetFace& f = faces[i + s];
        const int* lf = kTetFaces[f.local];
        parity[s] = odd_order(mesh.T(f.tet, lf[0]), mesh.T(f.tet, lf[1]), mesh.T(f.tet, lf[2]));
      }
      if (parity[0] == parity[1])
        throw InputError(file, name.tet(faces[i].tet) + " and " + name.tet(faces[i + 1].tet) +
                                   " lie on the same side of their shared triangle " + name.tuple(faces[i].key) +
                                   ": they overlap");
    }
    i = j;
  }
  return triangles;
}

// Each boundary edge in exactly two boundary triangles, once in each direction.
// Returns the number of boundary edges.
int check_boundary_edges(const RowMatrixX3i& F, const Namer& name, const std::string& file) {
  struct Edge {
    std::array<int, 2> key;
    bool forward;
  };
  std::vector<Edge> edges;
  edges.reserve(3 * F.rows());
  for (int f = 0; f < F.rows(); ++f)
    for (int i = 0; i < 3; ++i) {
      const int a = F(f, i), b = F(f, (i + 1) % 3);
      edges.push_back({{std::min(a, b), std::max(a, b)}, a < b});
    }
  std::sort(edges.begin(), edges.end(), [](const Edge& x, const Edge& y) {
    return x.key != y.key ? x.key < y.key : x.forward < y.forward;
  });
  int count = 0;
  for (size_t i = 0; i < edges.size();) {
    size_t j = i + 1;
    while (j < edges.size() && edges[j].key == edges[i].key) ++j;
    ++count;
    if (j - i != 2)
      throw InputError(file, "boundary edge " + name.tuple(edges[i].key) + " is shared by " + std::to_string(j - i) +
                                 " boundary triangles (non-manifold edge); a closed manifold surface has two");
    if (edges[i].forward == edges[i + 1].forward)
      throw InputError(file, "the boundary triangles at edge " + name.tuple(edges[i].key) +
                                 " are inconsistently oriented");
    i = j;
  }
  return count;
}

// The link of every vertex (the triangles opposite it in its tets) must be a sphere for
// an interior vertex and a disk for a boundary vertex: connected, with Euler
// characteristic 2 or 1. Otherwise the solid is not a 3-manifold there.
void check_vertex_links(const TetMesh& mesh, const std::vector<char>& on_boundary, const Namer& name,
                        const std::string& file) {
  const VertexTets vt = vertex_tets(mesh.T, mesh.num_vertices());
  std::vector<int> nbrs;
  std::vector<std::array<int, 2>> link_edges;
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    nbrs.clear();
    link_edges.clear();
    for (int p = vt.offset[v]; p < vt.offset[v + 1]; ++p) {
      const int t = vt.tet[p];
      std::array<int, 3> tri;
      for (int k = 0, n = 0; k < 4; ++k)
        if (mesh.T(t, k) != v) tri[n++] = mesh.T(t, k);
      for (int i = 0; i < 3; ++i) {
        nbrs.push_back(tri[i]);
        const int a = tri[i], b = tri[(i + 1) % 3];
        link_edges.push_back({std::min(a, b), std::max(a, b)});
      }
    }
    std::sort(nbrs.begin(), nbrs.end());
    nbrs.erase(std::unique(nbrs.begin(), nbrs.end()), nbrs.end());
    std::sort(link_edges.begin(), link_edges.end());
    link_edges.erase(std::unique(link_edges.begin(), link_edges.end()), link_edges.end());
    UnionFind uf(static_cast<int>(nbrs.size()));
    auto local = [&](int u) { return static_cast<int>(std::lower_bound(nbrs.begin(), nbrs.end(), u) - nbrs.begin()); };
    for (const auto& e : link_edges) uf.unite(local(e[0]), local(e[1]));
    const int chi = static_cast<int>(nbrs.size()) - static_cast<int>(link_edges.size()) +
                    (vt.offset[v + 1] - vt.offset[v]);
    const int expected = on_boundary[v] ? 1 : 2;
    if (uf.components() != 1 || chi != expected) {
      const std::string what = on_boundary[v] ? "the solid is pinched at boundary " : "the solid is not a manifold at interior ";
      throw InputError(file, what + name.vertex(v) + ": its link has " + std::to_string(uf.components()) +
                                 " component(s) and Euler characteristic " + std::to_string(chi) + ", not a " +
                                 (on_boundary[v] ? "disk (1)" : "sphere (2)"));
    }
  }
}

void check_boundary_components(const RowMatrixX3i& F, int num_vertices, const Namer& name, const std::string& file) {
  UnionFind uf(num_vertices);
  for (int f = 0; f < F.rows(); ++f) {
    uf.unite(F(f, 0), F(f, 1));
    uf.unite(F(f, 0), F(f, 2));
  }
  const std::vector<int> bv = boundary_vertices(F);
  const int components = uf.components() - (num_vertices - static_cast<int>(bv.size()));
  if (components == 1) return;
  const int root = uf.find(bv[0]);
  const int other = *std::find_if(bv.begin(), bv.end(), [&](int v) { return uf.find(v) != root; });
  throw InputError(file, "the boundary has " + std::to_string(components) +
                             " separate surfaces, not one (a cavity or a second shell): " + name.vertex(bv[0]) +
                             " and " + name.vertex(other) + " lie on different ones");
}

}  // namespace

CheckResult check_mesh(TetMesh& mesh, const std::string& file, const CheckOptions& options) {
  Namer name(options.index_base);
  CheckResult result;
  if (mesh.num_tets() == 0) throw InputError(file, "contains no tetrahedra");
  check_finite(mesh, name, file);
  check_indices(mesh, name, file);
  check_duplicate_tets(mesh, name, file);
  drop_unreferenced(mesh, name, result);
  name.original_vertex = result.kept_vertices;
  check_orientation(mesh, name, file, result);
  check_coincident_vertices(mesh, name, file);
  check_connected(mesh, name, file);
  const int triangles = check_triangles(mesh, name, file);
  const RowMatrixX3i F = boundary_faces(mesh.T);
  const int boundary_edges = check_boundary_edges(F, name, file);
  std::vector<char> on_boundary(mesh.num_vertices(), 0);
  const std::vector<int> bv = boundary_vertices(F);
  for (int v : bv) on_boundary[v] = 1;
  check_vertex_links(mesh, on_boundary, name, file);
  check_boundary_components(F, mesh.num_vertices(), name, file);
  const int chi_boundary = static_cast<int>(bv.size()) - boundary_edges + static_cast<int>(F.rows());
  if (chi_boundary != 2)
    throw InputError(file, "the boundary surface (" + std::to_string(bv.size()) + " vertices, " +
                               std::to_string(boundary_edges) + " edges, " + std::to_string(F.rows()) +
                               " triangles) has Euler characteristic " + std::to_string(chi_boundary) +
                               " (genus " + std::to_string((2 - chi_boundary) / 2) +
                               "), not 2: the solid is not a topological ball");
  const long chi_solid = static_cast<long>(mesh.num_vertices()) - static_cast<long>(unique_edges(mesh.T).size()) +
                         triangles - mesh.num_tets();
  if (chi_solid != 1)
    throw InputError(file, "the solid has Euler characteristic V-E+F-T = " + std::to_string(chi_solid) +
                               ", not 1: it is not a topological ball");
  return result;
}

}  // namespace ballmap
