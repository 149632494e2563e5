// SPDX-License-Identifier: GPL-3.0-or-later
// Boundary of a tet mesh: the outward-oriented triangles that belong to exactly one
// tet, the boundary vertex set, and the boundary as an OpenMesh triangle mesh.
#pragma once

#include <vector>

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include "ballmap/core/tet_mesh.h"

namespace ballmap {

// OpenMesh's default points are single precision; the sphere map needs the mesh's doubles.
struct SurfaceTraits : public OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
};
using SurfaceMesh = OpenMesh::TriMesh_ArrayKernelT<SurfaceTraits>;

// Face k of a positively oriented tet is opposite its vertex k; listed in this order
// its normal points out of the tet.
inline constexpr int kTetFaces[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};

// Triangles of T that belong to exactly one tet, oriented outward (for positively
// oriented tets): #F by 3, in the order of their tets, deterministic.
// Precondition: no triangle is shared by more than two tets (see check_mesh).
RowMatrixX3i boundary_faces(const RowMatrixX4i& T);

// Sorted, unique vertex indices used by F.
std::vector<int> boundary_vertices(const RowMatrixX3i& F);

// The boundary as an OpenMesh surface. Vertex i of the surface is mesh vertex
// tet_vertex[i]; faces keep the order and orientation of F.
// Precondition: F is an edge-manifold triangle set (OpenMesh rejects complex edges).
struct BoundarySurface {
  SurfaceMesh surface;
  std::vector<int> tet_vertex;  // surface vertex index -> TetMesh vertex index
};
BoundarySurface boundary_surface(const TetMesh& mesh, const RowMatrixX3i& F);

}  // namespace ballmap
