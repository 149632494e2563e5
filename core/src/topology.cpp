// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/core/topology.h"

#include <algorithm>

namespace ballmap {

namespace {
// Vertex-to-element incidence in compressed form, for elements of K vertices.
template <int K>
VertexTets vertex_incidence(const Eigen::Matrix<int, Eigen::Dynamic, K>& E, int num_vertices) {
  VertexTets vt;
  vt.offset.assign(num_vertices + 1, 0);
  for (int e = 0; e < E.rows(); ++e)
    for (int k = 0; k < K; ++k) ++vt.offset[E(e, k) + 1];
  for (int v = 0; v < num_vertices; ++v) vt.offset[v + 1] += vt.offset[v];
  vt.tet.resize(vt.offset.back());
  std::vector<int> fill(vt.offset.begin(), vt.offset.end() - 1);
  for (int e = 0; e < E.rows(); ++e)
    for (int k = 0; k < K; ++k) vt.tet[fill[E(e, k)]++] = e;
  return vt;
}
}  // namespace

VertexTets vertex_tets(const RowMatrixX4i& T, int num_vertices) { return vertex_incidence(T, num_vertices); }

VertexTets vertex_faces(const RowMatrixX3i& F, int num_vertices) { return vertex_incidence(F, num_vertices); }

std::vector<std::array<int, 2>> unique_edges(const RowMatrixX4i& T) {
  std::vector<std::array<int, 2>> edges;
  edges.reserve(6 * T.rows());
  for (int t = 0; t < T.rows(); ++t)
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j) edges.push_back({std::min(T(t, i), T(t, j)), std::max(T(t, i), T(t, j))});
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  return edges;
}

}  // namespace ballmap

namespace ballmap {

std::vector<TetFace> sorted_tet_faces(const RowMatrixX4i& T) {
  std::vector<TetFace> faces;
  faces.reserve(4 * T.rows());
  for (int t = 0; t < T.rows(); ++t)
    for (int k = 0; k < 4; ++k) {
      std::array<int, 3> key;
      for (int i = 0, n = 0; i < 4; ++i)
        if (i != k) key[n++] = T(t, i);
      std::sort(key.begin(), key.end());
      faces.push_back({key, t, k});
    }
  std::sort(faces.begin(), faces.end(), [](const TetFace& a, const TetFace& b) {
    return a.key != b.key ? a.key < b.key : a.tet < b.tet;
  });
  return faces;
}

}  // namespace ballmap
