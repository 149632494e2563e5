// SPDX-License-Identifier: GPL-3.0-or-later
// Boundary extraction: counts, outward orientation (divergence theorem), OpenMesh surface.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "ballmap/core/boundary.h"
#include "test_meshes.h"

using namespace ballmap;
using ballmap::testing::cube_grid;

namespace {
// Volume enclosed by a closed triangle surface: Σ a·(b×c)/6, positive when outward.
double enclosed_volume(const RowMatrixX3d& V, const RowMatrixX3i& F) {
  double vol = 0;
  for (int f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    vol += a.dot(b.cross(c)) / 6;
  }
  return vol;
}
}  // namespace

TEST(Boundary, CubeGridCountsAndOrientation) {
  const int n = 3;
  const TetMesh m = cube_grid(n, n, n);
  const RowMatrixX3i F = boundary_faces(m.T);
  EXPECT_EQ(F.rows(), 6 * n * n * 2);
  EXPECT_EQ(boundary_vertices(F).size(), static_cast<size_t>((n + 1) * (n + 1) * (n + 1) - (n - 1) * (n - 1) * (n - 1)));
  EXPECT_NEAR(enclosed_volume(m.V, F), n * n * n, 1e-12);
  // Every boundary triangle lies on a face of the cube and its normal points out of it.
  for (int f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = m.V.row(F(f, 0)), b = m.V.row(F(f, 1)), c = m.V.row(F(f, 2));
    const Eigen::Vector3d normal = (b - a).cross(c - a), centre = (a + b + c) / 3 - Eigen::Vector3d::Constant(1.5);
    EXPECT_GT(normal.dot(centre), 0) << "triangle " << f;
  }
}

TEST(Boundary, CavityGivesInwardFacingInnerShell) {
  const TetMesh m = cube_grid(3, 3, 3, [](int i, int j, int k) { return !(i == 1 && j == 1 && k == 1); });
  const RowMatrixX3i F = boundary_faces(m.T);
  EXPECT_EQ(F.rows(), 6 * 9 * 2 + 6 * 2);
  EXPECT_NEAR(enclosed_volume(m.V, F), 26, 1e-12);  // the cavity's shell subtracts its volume
}

TEST(Boundary, OpenMeshSurfaceIsClosedSphere) {
  const TetMesh m = cube_grid(2, 3, 2);
  const RowMatrixX3i F = boundary_faces(m.T);
  const BoundarySurface b = boundary_surface(m, F);
  EXPECT_EQ(static_cast<int>(b.surface.n_faces()), F.rows());
  EXPECT_EQ(b.surface.n_vertices(), b.tet_vertex.size());
  const int chi = static_cast<int>(b.surface.n_vertices()) - static_cast<int>(b.surface.n_edges()) +
                  static_cast<int>(b.surface.n_faces());
  EXPECT_EQ(chi, 2);
  for (auto v : b.surface.vertices()) {
    EXPECT_FALSE(b.surface.is_boundary(v));
    const auto p = b.surface.point(v);
    const int tv = b.tet_vertex[v.idx()];
    EXPECT_EQ(p[0], m.V(tv, 0));
    EXPECT_EQ(p[2], m.V(tv, 2));
  }
  // Halfedge orientation follows F: the first face's first halfedge goes F(0,0) -> F(0,1).
  const auto fh = b.surface.face_handle(0);
  bool found = false;
  for (auto h : b.surface.fh_range(fh))
    found |= b.tet_vertex[b.surface.from_vertex_handle(h).idx()] == F(0, 0) &&
             b.tet_vertex[b.surface.to_vertex_handle(h).idx()] == F(0, 1);
  EXPECT_TRUE(found);
}
