// SPDX-License-Identifier: GPL-3.0-or-later
// Geometry of tets: volumes, dihedral angles, masses (eq. 28), normalization.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "ballmap/core/geometry.h"
#include "ballmap/core/normalize.h"
#include "ballmap/core/orientation.h"
#include "test_meshes.h"

using namespace ballmap;
using ballmap::testing::corner_tet;
using ballmap::testing::cube_grid;

TEST(Geometry, CornerTetVolumeAndAngles) {
  const TetMesh m = corner_tet();
  EXPECT_DOUBLE_EQ(tet_volumes(m)[0], 1.0 / 6.0);
  const Eigen::Matrix<double, 1, 6> a = dihedral_angles(m).row(0);
  const double right = std::numbers::pi / 2, slanted = std::acos(1 / std::sqrt(3.0));
  // Edges (0,1), (0,2), (0,3) lie on the axes: right angles; the others meet the slanted face.
  for (int e = 0; e < 3; ++e) EXPECT_NEAR(a[e], right, 1e-14) << "edge " << e;
  for (int e = 3; e < 6; ++e) EXPECT_NEAR(a[e], slanted, 1e-14) << "edge " << e;
}

TEST(Geometry, RegularTetDihedralAngles) {
  const Eigen::Vector3d a(1, 1, 1), b(1, -1, -1), c(-1, 1, -1), d(-1, -1, 1);
  const double v = signed_volume(a, b, c, d);
  const auto angles = tet_dihedral_angles(a, b, c, d);
  for (int e = 0; e < 6; ++e) EXPECT_NEAR(angles[e], std::acos(1.0 / 3.0), 1e-14);
  EXPECT_NEAR(std::abs(v), 8.0 / 3.0, 1e-14);
}

TEST(Geometry, SwappingTwoVerticesNegatesVolumeKeepsAngles) {
  const Eigen::Vector3d a(0.1, 0.2, 0.3), b(1.3, -0.2, 0.1), c(0.2, 1.1, -0.4), d(0.3, 0.1, 1.7);
  EXPECT_DOUBLE_EQ(signed_volume(a, b, c, d), -signed_volume(a, c, b, d));
  EXPECT_EQ(orient3d(a, b, c, d), signed_volume(a, b, c, d) > 0 ? 1 : -1);
  EXPECT_EQ(orient3d(a, b, c, d), -orient3d(a, c, b, d));
  // The sum of the angles at the three edges of a vertex exceeds pi (spherical triangle).
  const auto ang = tet_dihedral_angles(a, b, c, d);
  EXPECT_GT(ang[0] + ang[1] + ang[2], std::numbers::pi);
}

TEST(Geometry, ExactOrientationOfNearlyCoplanarPoints) {
  const Eigen::Vector3d a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  EXPECT_EQ(orient3d(a, b, c, Eigen::Vector3d(0.3, 0.7, 0)), 0);
  EXPECT_EQ(orient3d(a, b, c, Eigen::Vector3d(0.3, 0.7, 1e-300)), 1);
  EXPECT_EQ(orient3d(a, b, c, Eigen::Vector3d(0.3, 0.7, -1e-300)), -1);
  // Far from the origin, the rounded determinant of these points is not reliable; the
  // predicate still sees the exact plane z = 0 through (1e15 + ...) points.
  const Eigen::Vector3d o(1e15, 1e15, 0);
  EXPECT_EQ(orient3d(o, o + Eigen::Vector3d(1, 0, 0), o + Eigen::Vector3d(0, 3, 0), o + Eigen::Vector3d(7, 5, 0)), 0);
  EXPECT_EQ(orient3d(o, o + Eigen::Vector3d(1, 0, 0), o + Eigen::Vector3d(0, 3, 0), o + Eigen::Vector3d(7, 5, 1)), 1);
}

TEST(Geometry, MassesSumToVolume) {
  const TetMesh m = cube_grid(3, 2, 4);
  EXPECT_NEAR(total_volume(m), 24.0, 1e-12);
  const Eigen::VectorXd mass = vertex_masses(m);
  EXPECT_NEAR(mass.sum(), 24.0, 1e-12);
  EXPECT_GT(mass.minCoeff(), 0);
  // A corner vertex of the Kuhn grid at the diagonal's start sees 6 tets of volume 1/6.
  EXPECT_NEAR(mass[0], 0.25, 1e-15);
  EXPECT_TRUE(volume_centroid(m).isApprox(Eigen::Vector3d(1.5, 1, 2), 1e-14));
}

TEST(Geometry, NormalizationToUnitBallVolume) {
  TetMesh m = cube_grid(2, 3, 1);
  m.V = (m.V * 0.37).rowwise() + Eigen::RowVector3d(5, -2, 1);
  Normalization n;
  const TetMesh u = normalized(m, &n);
  EXPECT_NEAR(total_volume(u), 4 * std::numbers::pi / 3, 1e-12);
  EXPECT_LT(volume_centroid(u).norm(), 1e-13);
  EXPECT_LT((n.to_input(u.V) - m.V).cwiseAbs().maxCoeff(), 1e-13);
  TetMesh flat = m;
  flat.V.col(2).setZero();
  EXPECT_THROW(normalization_for(flat), std::invalid_argument);
}
