// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/flipfix/clustering.h"

#include "ballmap/core/topology.h"
#include "ballmap/core/union_find.h"

namespace ballmap {

VertexGraph vertex_graph(const RowMatrixX4i& T, int num_vertices) {
  const std::vector<std::array<int, 2>> edges = unique_edges(T);
  VertexGraph g;
  g.offset.assign(num_vertices + 1, 0);
  for (const auto& [i, j] : edges) {
    ++g.offset[i + 1];
    ++g.offset[j + 1];
  }
  for (int v = 0; v < num_vertices; ++v) g.offset[v + 1] += g.offset[v];
  g.neighbor.resize(2 * edges.size());
  std::vector<int> next(g.offset.begin(), g.offset.end() - 1);
  // Edges are sorted by (i, j): the smaller neighbours of each vertex come first, increasing,
  // then the larger ones, increasing.
  for (const auto& [i, j] : edges) g.neighbor[next[j]++] = i;
  for (const auto& [i, j] : edges) g.neighbor[next[i]++] = j;
  return g;
}

std::vector<std::vector<int>> defect_clusters(const RowMatrixX4i& T, const std::vector<int>& bad,
                                              const RowMatrixX3i& F, const std::vector<int>& folded,
                                              int num_vertices) {
  UnionFind sets(num_vertices);
  std::vector<char> seed(num_vertices, 0);
  for (int t : bad)
    for (int i = 0; i < 4; ++i) {
      seed[T(t, i)] = 1;
      sets.unite(T(t, 0), T(t, i));
    }
  for (int f : folded)
    for (int i = 0; i < 3; ++i) {
      seed[F(f, i)] = 1;
      sets.unite(F(f, 0), F(f, i));
    }
  // Vertices in increasing order: each cluster starts at its smallest vertex, and lists grow sorted.
  std::vector<int> cluster_of_root(num_vertices, -1);
  std::vector<std::vector<int>> clusters;
  for (int v = 0; v < num_vertices; ++v) {
    if (!seed[v]) continue;
    int& c = cluster_of_root[sets.find(v)];
    if (c < 0) {
      c = static_cast<int>(clusters.size());
      clusters.emplace_back();
    }
    clusters[c].push_back(v);
  }
  return clusters;
}

}  // namespace ballmap
