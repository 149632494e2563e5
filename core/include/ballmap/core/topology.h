// SPDX-License-Identifier: GPL-3.0-or-later
// Combinatorial adjacency of a tet mesh: vertex-to-tet incidence in compressed
// form, and the unique edges and triangles, for checks and for the Laplacians.
#pragma once

#include <array>
#include <vector>

#include "ballmap/core/tet_mesh.h"

namespace ballmap {

// Tets incident to each vertex: tets of vertex v are tet[offset[v] .. offset[v+1]).
struct VertexTets {
  std::vector<int> offset;  // #V + 1
  std::vector<int> tet;     // 4 #T, increasing tet index within each vertex
};
VertexTets vertex_tets(const RowMatrixX4i& T, int num_vertices);
// The same incidence for triangles: the triangles of vertex v are tet[offset[v] .. offset[v+1]).
VertexTets vertex_faces(const RowMatrixX3i& F, int num_vertices);

// One face of one tet: key holds its vertex indices sorted, local the opposite vertex
// slot k (the face is kTetFaces[k] of the tet).
struct TetFace {
  std::array<int, 3> key;
  int tet;
  int local;
};
// All 4 #T tet faces sorted by (key, tet): the tets sharing a triangle are adjacent.
std::vector<TetFace> sorted_tet_faces(const RowMatrixX4i& T);

// Unique undirected edges (i < j), sorted lexicographically.
std::vector<std::array<int, 2>> unique_edges(const RowMatrixX4i& T);

}  // namespace ballmap
