// SPDX-License-Identifier: GPL-3.0-or-later
// Clusters of defects (bad tets and folded triangles sharing vertices) and the vertex graph
// over which their repair regions grow ring by ring.
#pragma once

#include <vector>

#include "ballmap/core/boundary.h"
#include "ballmap/core/tet_mesh.h"

namespace ballmap {

// Vertex adjacency of a tet mesh in compressed form: the neighbours of v (the vertices
// sharing an edge with v) are neighbor[offset[v] .. offset[v+1]), increasing.
struct VertexGraph {
  std::vector<int> offset;    // #V + 1
  std::vector<int> neighbor;  // 2 #E
};
VertexGraph vertex_graph(const RowMatrixX4i& T, int num_vertices);

// Connected groups of defects, two defects being connected when they share a vertex.
// bad: tet rows of T, folded: triangle rows of F. Each cluster is the sorted list of the
// vertices of its defects; clusters are ordered by their smallest vertex.
std::vector<std::vector<int>> defect_clusters(const RowMatrixX4i& T, const std::vector<int>& bad,
                                              const RowMatrixX3i& F, const std::vector<int>& folded,
                                              int num_vertices);

}  // namespace ballmap
