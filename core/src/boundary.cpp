// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/core/boundary.h"

#include <algorithm>
#include <stdexcept>
#include <utility>

#include "ballmap/core/topology.h"

namespace ballmap {

RowMatrixX3i boundary_faces(const RowMatrixX4i& T) {
  const std::vector<TetFace> faces = sorted_tet_faces(T);
  std::vector<std::pair<int, int>> single;  // (tet, local) of faces in exactly one tet
  for (size_t i = 0; i < faces.size();) {
    size_t j = i + 1;
    while (j < faces.size() && faces[j].key == faces[i].key) ++j;
    if (j - i == 1) single.emplace_back(faces[i].tet, faces[i].local);
    i = j;
  }
  std::sort(single.begin(), single.end());
  RowMatrixX3i F(static_cast<int>(single.size()), 3);
  for (int f = 0; f < F.rows(); ++f) {
    const auto [t, k] = single[f];
    for (int i = 0; i < 3; ++i) F(f, i) = T(t, kTetFaces[k][i]);
  }
  return F;
}

std::vector<int> boundary_vertices(const RowMatrixX3i& F) {
  std::vector<int> v(F.data(), F.data() + F.size());
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  return v;
}

BoundarySurface boundary_surface(const TetMesh& mesh, const RowMatrixX3i& F) {
  BoundarySurface b;
  b.tet_vertex = boundary_vertices(F);
  std::vector<int> local(mesh.num_vertices(), -1);
  for (size_t i = 0; i < b.tet_vertex.size(); ++i) {
    const int v = b.tet_vertex[i];
    local[v] = static_cast<int>(i);
    b.surface.add_vertex(SurfaceMesh::Point(mesh.V(v, 0), mesh.V(v, 1), mesh.V(v, 2)));
  }
  for (int f = 0; f < F.rows(); ++f) {
    const auto h = b.surface.add_face(SurfaceMesh::VertexHandle(local[F(f, 0)]),
                                      SurfaceMesh::VertexHandle(local[F(f, 1)]),
                                      SurfaceMesh::VertexHandle(local[F(f, 2)]));
    if (!h.is_valid())
      throw std::invalid_argument("boundary_surface: boundary triangle " + std::to_string(f) +
                                  " makes a non-manifold edge or vertex");
  }
  return b;
}

}  // namespace ballmap
