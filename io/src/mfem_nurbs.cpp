// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/io/mfem_nurbs.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <deque>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <utility>
#include <vector>

#include "ballmap/core/error.h"
#include "ballmap/core/union_find.h"
#include "ballmap/io/atomic_write.h"
#include "ballmap/io/text_reader.h"

namespace ballmap {

namespace {

using Corner = std::array<int, 3>;  // (u, v, w) in {0,1}³

// MFEM's hexahedron (mesh/hexahedron.cpp, fem/geom.cpp): vertices, edges (0,2,4,6 along u, 1,3,5,7
// along v, 8..11 along w, each from its lower to its higher parameter) and outward faces.
constexpr std::array<Corner, 8> kCorners = {{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                             {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}}};
constexpr int kEdges[12][2] = {{0, 1}, {1, 2}, {3, 2}, {0, 3}, {4, 5}, {5, 6},
                               {7, 6}, {4, 7}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
int edge_direction(int k) { return k < 8 ? k % 2 : 2; }
// The MFEM face of each side, indexed by Side - 1 (west, east, south, north, front, back).
constexpr int kSideFaces[6][4] = {{3, 0, 4, 7}, {1, 2, 6, 5}, {0, 1, 5, 4},
                                  {2, 3, 7, 6}, {3, 2, 1, 0}, {4, 5, 6, 7}};
constexpr int kHexahedron = 5, kSquare = 3;

int corner_index(const Corner& c) {
  return static_cast<int>(std::find(kCorners.begin(), kCorners.end(), c) - kCorners.begin());
}

// The corner of f.second glued to corner c of f.first's side.
Corner glued_corner(const Interface& f, const Corner& c) {
  Corner out{};
  for (int d = 0; d < 3; ++d) out[f.direction_map[d]] = f.same_orientation[d] ? c[d] : 1 - c[d];
  return out;
}

std::vector<Corner> side_corners(Side s) {
  std::vector<Corner> out;
  for (const Corner& c : kCorners)
    if (c[side_direction(s)] == (side_at_end(s) ? 1 : 0)) out.push_back(c);
  return out;
}

std::string number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

// The global vertex of each patch corner: corners glued by the interfaces share one.
std::vector<std::array<int, 8>> patch_vertices(const Multipatch& mp, int* num_vertices) {
  const int np = static_cast<int>(mp.patches.size());
  UnionFind sets(8 * np);
  for (const Interface& f : mp.interfaces)
    for (const Corner& c : side_corners(f.first.side))
      sets.unite(8 * f.first.patch + corner_index(c), 8 * f.second.patch + corner_index(glued_corner(f, c)));
  std::vector<int> id(8 * np, -1);
  std::vector<std::array<int, 8>> out(np);
  *num_vertices = 0;
  for (int i = 0; i < 8 * np; ++i) {
    int& r = id[sets.find(i)];
    if (r < 0) r = (*num_vertices)++;
    out[i / 8][i % 8] = r;
  }
  return out;
}

struct EdgeTable {
  std::vector<std::pair<int, int>> ends;  // as listed: the knot vector runs from first to second
  std::vector<int> knot_vector;
  int num_knot_vectors = 0;
};

std::vector<double> reversed_knots(const BSplineBasis& b) {
  std::vector<double> k = b.knots();
  std::reverse(k.begin(), k.end());
  for (double& t : k) t = b.lo() + b.hi() - t;
  return k;
}

// Lists each patch edge once and orients it so that, in every patch, the four edges along one
// direction all agree or all disagree with it (MFEM's CheckPatches); the edges so linked form
// one knot-vector class, whose patch knot vectors must agree up to reversal.
EdgeTable edge_table(const Multipatch& mp, const std::vector<std::array<int, 8>>& V) {
  const int np = static_cast<int>(mp.patches.size());
  EdgeTable t;
  std::map<std::pair<int, int>, int> index;
  std::vector<std::array<int, 12>> patch_edge(np);
  std::vector<std::vector<std::pair<int, int>>> uses;  // (patch, local edge) per edge
  for (int p = 0; p < np; ++p)
    for (int k = 0; k < 12; ++k) {
      const int a = V[p][kEdges[k][0]], b = V[p][kEdges[k][1]];
      if (a == b)
        throw std::invalid_argument("MFEM export: edge " + std::to_string(k) + " of patch " + std::to_string(p) +
                                    " joins a vertex to itself");
      auto [it, fresh] = index.emplace(std::minmax(a, b), static_cast<int>(t.ends.size()));
      if (fresh) {
        t.ends.emplace_back(-1, -1);
        uses.emplace_back();
      }
      patch_edge[p][k] = it->second;
      uses[it->second].emplace_back(p, k);
    }
  t.knot_vector.assign(t.ends.size(), -1);
  std::vector<std::vector<double>> class_knots;
  for (size_t start = 0; start < t.ends.size(); ++start) {
    if (t.knot_vector[start] >= 0) continue;
    const int kv = t.num_knot_vectors++;
    const auto [p0, k0] = uses[start][0];
    t.ends[start] = {V[p0][kEdges[k0][0]], V[p0][kEdges[k0][1]]};
    t.knot_vector[start] = kv;
    class_knots.push_back(mp.patches[p0].bases[edge_direction(k0)].knots());
    std::deque<int> queue{static_cast<int>(start)};
    while (!queue.empty()) {
      const int e = queue.front();
      queue.pop_front();
      for (const auto& [p, k] : uses[e]) {
        const bool agrees = t.ends[e].first == V[p][kEdges[k][0]];
        const int d = edge_direction(k);
        const BSplineBasis& basis = mp.patches[p].bases[d];
        if ((agrees ? basis.knots() : reversed_knots(basis)) != class_knots[kv])
          throw std::invalid_argument("MFEM export: patch " + std::to_string(p) + " direction " + std::to_string(d) +
                                      " has other knots than the patches it shares edges with");
        for (int k2 = 0; k2 < 12; ++k2) {
          if (edge_direction(k2) != d) continue;
          const int e2 = patch_edge[p][k2];
          const int a = V[p][kEdges[k2][0]], b = V[p][kEdges[k2][1]];
          const std::pair<int, int> want = agrees ? std::pair(a, b) : std::pair(b, a);
          if (t.knot_vector[e2] < 0) {
            t.ends[e2] = want;
            t.knot_vector[e2] = kv;
            queue.push_back(e2);
          } else if (t.ends[e2] != want) {
            throw std::invalid_argument("MFEM export: the edges of patch " + std::to_string(p) + " along direction " +
                                        std::to_string(d) + " cannot be oriented consistently");
          }
        }
      }
    }
  }
  return t;
}

// A numbering of the vertices in which every edge runs from its lower to its higher number, if
// there is one: Kahn's topological sort (the lowest old number first, for a deterministic file).
std::optional<std::vector<int>> ascending_numbers(int num_vertices, const std::vector<std::pair<int, int>>& edges) {
  std::vector<std::vector<int>> out(num_vertices);
  std::vector<int> in_degree(num_vertices, 0);
  for (const auto& [a, b] : edges) {
    out[a].push_back(b);
    ++in_degree[b];
  }
  std::set<int> ready;
  for (int v = 0; v < num_vertices; ++v)
    if (in_degree[v] == 0) ready.insert(v);
  std::vector<int> number(num_vertices, -1);
  int next = 0;
  while (!ready.empty()) {
    const int v = *ready.begin();
    ready.erase(ready.begin());
    number[v] = next++;
    for (int w : out[v])
      if (--in_degree[w] == 0) ready.insert(w);
  }
  if (next < num_vertices) return std::nullopt;  // a cycle
  return number;
}

// Renumbers the vertices so that every listed edge runs from its lower to its higher number,
// reversing whole knot-vector classes (each class is consistent in either direction) as needed:
// the classes are oriented one after the other, backtracking when the edges so far form a cycle.
// MFEM needs this. Mesh::LoadPatchTopo (mesh/mesh.cpp) keeps each `edges` row in the order written,
// though Mesh::GetEdgeVertices documents the rows as sorted, and NURBSExtension::CheckKVDirection
// (mesh/nurbs.cpp), which tells whether a patch runs with or against a knot vector, reads a row
// written high to low as reversed. NURBSExtension::Load and CreateComprehensiveKV give every patch
// its class's knot vector, taken from the first patch of the class, flipped by that reading: with
// rows high to low a patch may be evaluated on its own knots reversed, a different spline unless
// they are symmetric. With every row low to high that reading agrees with the orientation
// LoadPatchTopo gives the row (KnotVec, CheckPatches), which is the direction written.
void number_edges_ascending(EdgeTable& t, std::vector<std::array<int, 8>>& V, int num_vertices) {
  std::vector<std::vector<int>> members(t.num_knot_vectors);
  for (size_t e = 0; e < t.ends.size(); ++e) members[t.knot_vector[e]].push_back(static_cast<int>(e));
  std::vector<std::pair<int, int>> directed;
  const std::function<bool(int)> orient = [&](int kv) {
    if (kv == t.num_knot_vectors) return true;
    for (const bool reverse : {false, true}) {
      for (int e : members[kv]) directed.push_back(reverse ? std::pair(t.ends[e].second, t.ends[e].first) : t.ends[e]);
      if (ascending_numbers(num_vertices, directed) && orient(kv + 1)) {
        if (reverse)
          for (int e : members[kv]) std::swap(t.ends[e].first, t.ends[e].second);
        return true;
      }
      directed.resize(directed.size() - members[kv].size());
    }
    return false;
  };
  if (!orient(0))
    throw std::invalid_argument("MFEM export: no vertex numbering lets every edge run from its lower to its higher vertex");
  const std::vector<int> number = *ascending_numbers(num_vertices, t.ends);
  for (auto& corners : V)
    for (int& v : corners) v = number[v];
  for (auto& [a, b] : t.ends) {
    a = number[a];
    b = number[b];
  }
}

void write_knot_vector(std::ostream& out, const BSplineBasis& b) {
  out << b.degree() << " " << b.count();
  for (double t : b.knots()) out << " " << number(t);
  out << "\n";
}

}  // namespace

void write_mfem_nurbs(const std::string& path, const Multipatch& mp) {
  int num_vertices = 0;
  std::vector<std::array<int, 8>> V = patch_vertices(mp, &num_vertices);
  EdgeTable edges = edge_table(mp, V);
  number_edges_ascending(edges, V, num_vertices);
  write_atomically(path, [&](std::ostream& out) {
    out << "MFEM NURBS mesh v1.0\n\n# written by ballmap: " << mp.patches.size()
        << " B-spline patches (weights 1)\n\ndimension\n3\n\nelements\n" << mp.patches.size() << "\n";
    for (size_t p = 0; p < V.size(); ++p) {
      out << p + 1 << " " << kHexahedron;
      for (int v : V[p]) out << " " << v;
      out << "\n";
    }
    out << "\nboundary\n" << mp.boundary.size() << "\n";
    for (size_t b = 0; b < mp.boundary.size(); ++b) {
      // Outward, from its lowest vertex: its first two edges then run with their knot vectors, as
      // NURBSExtension::CheckBdrPatches (mesh/nurbs.cpp) wants, since GetBdrPatchKnotVectors gives
      // a boundary element the knot vectors of its edges unflipped.
      std::array<int, 4> quad;
      for (int i = 0; i < 4; ++i) quad[i] = V[mp.boundary[b].patch][kSideFaces[static_cast<int>(mp.boundary[b].side) - 1][i]];
      std::rotate(quad.begin(), std::min_element(quad.begin(), quad.end()), quad.end());
      out << b + 1 << " " << kSquare;
      for (int v : quad) out << " " << v;
      out << "\n";
    }
    out << "\nedges\n" << edges.ends.size() << "\n";
    for (size_t e = 0; e < edges.ends.size(); ++e)
      out << edges.knot_vector[e] << " " << edges.ends[e].first << " " << edges.ends[e].second << "\n";
    out << "\nvertices\n" << num_vertices << "\n\npatches\n";
    for (size_t p = 0; p < mp.patches.size(); ++p) {
      const TensorVolume& P = mp.patches[p];
      out << "\n# patch " << p << "\n\nknotvectors\n3\n";
      for (const BSplineBasis& b : P.bases) write_knot_vector(out, b);
      out << "\ndimension\n3\n\ncontrolpoints_cartesian\n";
      for (Eigen::Index r = 0; r < P.control.rows(); ++r)
        out << number(P.control(r, 0)) << " " << number(P.control(r, 1)) << " " << number(P.control(r, 2)) << " 1\n";
    }
  });
}

namespace {

class MfemReader {
 public:
  explicit MfemReader(const std::string& path) : in_(path) { in_.set_hash_comments(true); }
  Multipatch read();

 private:
  [[noreturn]] void fail(const std::string& fault) const { throw InputError(in_.path(), fault); }
  void keyword(const char* word) {
    const std::string_view tok = in_.token(word);
    if (tok != word) in_.fail("expected '" + std::string(word) + "', found '" + std::string(tok.substr(0, 40)) + "'");
  }
  int count(const char* what, int64_t max) {
    const int64_t n = in_.integer(what);
    if (n < 0 || n > max) in_.fail(std::string(what) + " " + std::to_string(n) + " is out of range");
    return static_cast<int>(n);
  }
  TensorVolume patch(int p);
  Interface glue(const PatchSide& a, const PatchSide& b) const;
  void check_edges(int num_vertices);
  void check_knots(const Multipatch& mp) const;

  TextReader in_;
  std::vector<std::array<int, 8>> V_;
  std::vector<std::array<int, 4>> boundary_;
  std::vector<std::array<int, 3>> edges_;  // kv, a, b
};

TensorVolume MfemReader::patch(int p) {
  const std::string where = "patch " + std::to_string(p);
  keyword("knotvectors");
  if (in_.integer("the number of knot vectors") != 3) in_.fail(where + ": not 3 knot vectors");
  std::array<std::optional<BSplineBasis>, 3> bases;
  for (int d = 0; d < 3; ++d) {
    const int degree = count("degree", 64);
    const int ncp = count("number of control points", static_cast<int64_t>(in_.contents().size()));
    std::vector<double> knots(static_cast<size_t>(ncp) + degree + 1);
    for (double& t : knots) t = in_.real("knot");
    try {
      bases[d] = BSplineBasis(degree, std::move(knots));
    } catch (const std::invalid_argument& e) {
      in_.fail(where + " knot vector " + std::to_string(d) + ": " + e.what());
    }
  }
  keyword("dimension");
  if (in_.integer("dimension") != 3) in_.fail(where + ": dimension is not 3");
  const std::string_view kind = in_.token("controlpoints");
  const bool cartesian = kind == "controlpoints_cartesian";
  if (!cartesian && kind != "controlpoints" && kind != "controlpoints_homogeneous")
    in_.fail(where + ": expected controlpoints, controlpoints_homogeneous or controlpoints_cartesian, found '" +
             std::string(kind.substr(0, 40)) + "'");
  const int64_t n = static_cast<int64_t>(bases[0]->count()) * bases[1]->count() * bases[2]->count();
  if (n > static_cast<int64_t>(in_.contents().size())) in_.fail(where + ": more control points than the file holds");
  Eigen::Matrix<double, Eigen::Dynamic, 3> P(n, 3);
  for (int64_t r = 0; r < n; ++r) {
    for (int d = 0; d < 3; ++d) P(r, d) = in_.real("control point coordinate");
    const double w = in_.real("weight");
    if (w != 1)
      in_.fail(where + ": control point " + std::to_string(r) + " has weight " + number(w) +
               "; ballmap reads B-splines (weight 1) only");
  }
  return TensorVolume({*bases[0], *bases[1], *bases[2]}, std::move(P));
}

// The interface of two sides with the same vertices: directions and orientations from where
// the corners of a's side go.
Interface MfemReader::glue(const PatchSide& a, const PatchSide& b) const {
  auto image = [&](const Corner& c) {
    const int g = V_[a.patch][corner_index(c)];
    return kCorners[std::find(V_[b.patch].begin(), V_[b.patch].end(), g) - V_[b.patch].begin()];
  };
  Interface f{a, b, {}, {}};
  const int n = side_direction(a.side);
  f.direction_map[n] = side_direction(b.side);
  f.same_orientation[n] = side_at_end(a.side) == side_at_end(b.side);
  Corner c0{0, 0, 0};
  c0[n] = side_at_end(a.side) ? 1 : 0;
  for (int t = 0; t < 3; ++t) {
    if (t == n) continue;
    Corner c1 = c0;
    c1[t] = 1;
    const Corner i0 = image(c0), i1 = image(c1);
    for (int d = 0; d < 3; ++d)
      if (i0[d] != i1[d]) {
        f.direction_map[t] = d;
        f.same_orientation[t] = i0[d] == 0;
      }
  }
  return f;
}

// MFEM's CheckPatches: every patch edge listed, and the four edges of a patch along one
// direction in one knot-vector class, all oriented with the patch or all against it.
void MfemReader::check_edges(int num_vertices) {
  std::map<std::pair<int, int>, int> listed;
  for (size_t e = 0; e < edges_.size(); ++e) {
    const auto [kv, a, b] = edges_[e];
    if (kv < 0 || a < 0 || b < 0 || a >= num_vertices || b >= num_vertices || a == b)
      fail("edge " + std::to_string(e) + " (" + std::to_string(kv) + " " + std::to_string(a) + " " + std::to_string(b) +
           ") has a bad knot-vector or vertex index");
    if (!listed.emplace(std::minmax(a, b), static_cast<int>(e)).second)
      fail("edge " + std::to_string(e) + " between vertices " + std::to_string(a) + " and " + std::to_string(b) +
           " is listed twice");
  }
  size_t used = 0;
  std::map<std::pair<int, int>, bool> seen;
  for (size_t p = 0; p < V_.size(); ++p) {
    std::array<std::optional<int>, 3> signed_kv;
    for (int k = 0; k < 12; ++k) {
      const int a = V_[p][kEdges[k][0]], b = V_[p][kEdges[k][1]];
      const auto it = listed.find(std::minmax(a, b));
      if (it == listed.end())
        fail("edges: no entry for edge " + std::to_string(a) + "-" + std::to_string(b) + " of element " + std::to_string(p));
      if (seen.emplace(it->first, true).second) ++used;
      const auto& [kv, ea, eb] = edges_[it->second];
      const int s = ea == a ? kv : -1 - kv;
      const int d = edge_direction(k);
      if (!signed_kv[d]) signed_kv[d] = s;
      if (*signed_kv[d] != s)
        fail("edges: the edges of element " + std::to_string(p) + " along its direction " + std::to_string(d) +
             " have different knot vectors or orientations");
    }
  }
  if (used != edges_.size()) fail("edges: " + std::to_string(edges_.size() - used) + " entries are no element edge");
}

// The knot vectors MFEM evaluates a patch with are those of its class, taken from the first patch
// of the class and flipped per patch by NURBSExtension::CheckKVDirection (mesh/nurbs.cpp; see
// NURBSExtension::Load and CreateComprehensiveKV): with the rows of `edges` kept as written, that
// reads patch p as running with its knot vector along direction d iff vertex 0 of p has the lower
// number of the edge from it along d. The file describes the spline it lists only if those are the
// patch's own knot vectors (to MFEM's knot tolerance, KnotVector::Difference).
void MfemReader::check_knots(const Multipatch& mp) const {
  constexpr int kAlong[3] = {1, 3, 4};  // the corner next to corner 0 along u, v, w
  std::map<int, std::pair<int, int>> first;  // knot-vector class -> (patch, direction)
  std::map<std::pair<int, int>, int> listed;
  for (const auto& [kv, a, b] : edges_) listed.emplace(std::minmax(a, b), kv);
  const auto rising = [&](int p, int d) { return V_[p][0] < V_[p][kAlong[d]]; };
  for (size_t p = 0; p < V_.size(); ++p)
    for (int d = 0; d < 3; ++d) {
      const int kv = listed.at(std::minmax(V_[p][0], V_[p][kAlong[d]]));
      const auto [q, dq] = first.emplace(kv, std::pair(static_cast<int>(p), d)).first->second;
      const BSplineBasis& from = mp.patches[q].bases[dq];
      const std::vector<double> mfem = rising(q, dq) == rising(static_cast<int>(p), d) ? from.knots() : reversed_knots(from);
      const std::vector<double>& own = mp.patches[p].bases[d].knots();
      const double tol = 2 * std::numeric_limits<double>::epsilon() * std::max(1.0, std::abs(from.lo()) + std::abs(from.hi()));
      const bool same = mfem.size() == own.size() &&
                        std::equal(own.begin(), own.end(), mfem.begin(), [&](double x, double y) { return std::abs(x - y) <= tol; });
      if (!same)
        fail("patch " + std::to_string(p) + " direction " + std::to_string(d) + ": MFEM evaluates it with the knot vector of patch " +
             std::to_string(q) + " direction " + std::to_string(dq) + (mfem == from.knots() ? "" : " reversed") +
             " (the orientation it takes from the vertex numbers of their edges), not with its own");
    }
}

Multipatch MfemReader::read() {
  std::string header(in_.rest_of_line());
  while (!header.empty() && std::isspace(static_cast<unsigned char>(header.back()))) header.pop_back();
  if (header != "MFEM NURBS mesh v1.0")
    fail("line 1 is '" + header.substr(0, 40) + "', not 'MFEM NURBS mesh v1.0'");
  const int64_t max_entries = static_cast<int64_t>(in_.contents().size());
  keyword("dimension");
  if (in_.integer("dimension") != 3) in_.fail("dimension is not 3; ballmap reads volumes");
  keyword("elements");
  V_.resize(count("number of elements", max_entries));
  for (auto& v : V_) {
    in_.integer("element attribute");
    if (in_.integer("element geometry") != kHexahedron) in_.fail("element is not a hexahedron (geometry 5)");
    for (int& x : v) x = static_cast<int>(in_.integer("element vertex"));
  }
  if (V_.empty()) fail("no elements");
  keyword("boundary");
  boundary_.resize(count("number of boundary elements", max_entries));
  for (auto& q : boundary_) {
    in_.integer("boundary attribute");
    if (in_.integer("boundary geometry") != kSquare) in_.fail("boundary element is not a square (geometry 3)");
    for (int& x : q) x = static_cast<int>(in_.integer("boundary vertex"));
  }
  keyword("edges");
  edges_.resize(count("number of edges", max_entries));
  for (auto& e : edges_)
    for (int& x : e) x = static_cast<int>(in_.integer("edge entry"));
  keyword("vertices");
  const int num_vertices = count("number of vertices", max_entries);
  keyword("patches");
  Multipatch mp;
  for (size_t p = 0; p < V_.size(); ++p) mp.patches.push_back(patch(static_cast<int>(p)));
  if (!in_.at_end()) in_.fail("unexpected '" + std::string(in_.token("").substr(0, 40)) + "' after the last patch");

  for (size_t p = 0; p < V_.size(); ++p) {
    std::array<int, 8> s = V_[p];
    std::sort(s.begin(), s.end());
    if (s[0] < 0 || s[7] >= num_vertices)
      fail("element " + std::to_string(p) + " has a vertex outside 0.." + std::to_string(num_vertices - 1));
    if (std::adjacent_find(s.begin(), s.end()) != s.end()) fail("element " + std::to_string(p) + " repeats a vertex");
  }
  check_edges(num_vertices);
  check_knots(mp);
  std::map<std::array<int, 4>, std::vector<PatchSide>> faces;
  for (size_t p = 0; p < V_.size(); ++p)
    for (int s = 1; s <= 6; ++s) {
      std::array<int, 4> key;
      for (int i = 0; i < 4; ++i) key[i] = V_[p][kSideFaces[s - 1][i]];
      std::sort(key.begin(), key.end());
      faces[key].push_back({static_cast<int>(p), static_cast<Side>(s)});
    }
  std::map<std::array<int, 4>, bool> open;  // faces of one patch: listed in `boundary` yet?
  for (const auto& [key, sides] : faces) {
    if (sides.size() > 2) fail("vertices " + std::to_string(key[0]) + " " + std::to_string(key[1]) + " " +
                               std::to_string(key[2]) + " " + std::to_string(key[3]) + " bound more than two patch sides");
    if (sides.size() == 2) mp.interfaces.push_back(glue(sides[0], sides[1]));
    else open[key] = false;
  }
  for (size_t b = 0; b < boundary_.size(); ++b) {
    std::array<int, 4> key = boundary_[b];
    std::sort(key.begin(), key.end());
    const auto it = open.find(key);
    if (it == open.end() || it->second)
      fail("boundary element " + std::to_string(b) + " is " + (it == open.end() ? "not an unshared patch side" : "listed twice"));
    it->second = true;
  }
  if (boundary_.size() != open.size())
    fail("boundary lists " + std::to_string(boundary_.size()) + " quads, but " + std::to_string(open.size()) +
         " patch sides are in no interface");
  for (const auto& [key, sides] : faces)
    if (sides.size() == 1) mp.boundary.push_back(sides[0]);
  auto order = [](const PatchSide& a, const PatchSide& b) {
    return std::pair(a.patch, static_cast<int>(a.side)) < std::pair(b.patch, static_cast<int>(b.side));
  };
  std::sort(mp.boundary.begin(), mp.boundary.end(), order);
  std::sort(mp.interfaces.begin(), mp.interfaces.end(),
            [&](const Interface& a, const Interface& b) { return order(a.first, b.first); });
  return mp;
}

}  // namespace

Multipatch read_mfem_nurbs(const std::string& path) { return MfemReader(path).read(); }

}  // namespace ballmap
