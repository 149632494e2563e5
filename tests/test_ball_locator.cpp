// SPDX-License-Identifier: GPL-3.0-or-later
// Point location in a ball mesh: tet centroids, random points, exact linear interpolation, and
// points between the polyhedral boundary and the sphere located on the boundary.
#include <gtest/gtest.h>

#include <random>

#include <Eigen/Geometry>

#include "ballmap/core/boundary.h"
#include "ballmap/fit/ball_locator.h"
#include "test_ball_mesh.h"

using namespace ballmap;

namespace {

// Uniform random points: in the unit ball (radius 1) or with norm in [r0, r1].
RowMatrixX3d random_points(int n, double r0, double r1, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1), r(r0, r1);
  RowMatrixX3d X(n, 3);
  for (int i = 0; i < n;) {
    const Eigen::Vector3d x(u(rng), u(rng), u(rng));
    if (x.norm() > 1 || x.norm() < 1e-3) continue;
    X.row(i++) = (r1 > 0 ? r(rng) * x.normalized() : x).transpose();
  }
  return X;
}

Eigen::Vector3d located_point(const TetMesh& m, const BallLocation& loc, int i) {
  Eigen::Vector3d y = Eigen::Vector3d::Zero();
  for (int j = 0; j < 4; ++j) y += loc.bary(i, j) * m.V.row(m.T(loc.tet(i), j)).transpose();
  return y;
}

}  // namespace

TEST(BallLocator, EveryCentroidInItsTet) {
  const TetMesh m = ballmap::testing::radial_ball(8);
  RowMatrixX3d C(m.num_tets(), 3);
  for (int t = 0; t < m.num_tets(); ++t)
    C.row(t) = 0.25 * (m.V.row(m.T(t, 0)) + m.V.row(m.T(t, 1)) + m.V.row(m.T(t, 2)) + m.V.row(m.T(t, 3)));
  const BallLocation loc = BallLocator(m).locate(C);
  EXPECT_EQ(loc.num_outside, 0);
  for (int t = 0; t < m.num_tets(); ++t) {
    ASSERT_EQ(loc.tet(t), t);
    for (int j = 0; j < 4; ++j) EXPECT_NEAR(loc.bary(t, j), 0.25, 1e-12);
  }
}

TEST(BallLocator, RandomPointsReproducedAndLinearFunctionsExact) {
  const TetMesh m = ballmap::testing::radial_ball(10);
  const RowMatrixX3d X = random_points(20000, 0, 0, 1);
  const BallLocation loc = BallLocator(m).locate(X);
  Eigen::Matrix3d A;
  A << 2, -1, 0.5, 0.3, 1.5, -2, 1, 0.25, 3;
  const Eigen::Vector3d b(0.1, -7, 3);
  const RowMatrixX3d F = (m.V * A.transpose()).rowwise() + b.transpose();
  const Eigen::MatrixXd f = barycentric_interpolate(m.T, loc, F);
  long inside = 0;
  for (int i = 0; i < X.rows(); ++i) {
    EXPECT_GE(loc.bary.row(i).minCoeff(), -1e-12);
    EXPECT_NEAR(loc.bary.row(i).sum(), 1, 1e-12);
    const Eigen::Vector3d y = located_point(m, loc, i);
    if (loc.outside[i]) {
      EXPECT_GT(X.row(i).norm(), 0.9);  // only next to the sphere
      continue;
    }
    ++inside;
    EXPECT_LT((y - X.row(i).transpose()).norm(), 1e-14);
    EXPECT_LT((f.row(i).transpose() - (A * X.row(i).transpose() + b)).norm(), 1e-12);
  }
  EXPECT_EQ(inside + loc.num_outside, X.rows());
  EXPECT_GT(loc.num_outside, 0);  // the polyhedron misses some of the ball
  EXPECT_LT(loc.num_outside, X.rows() / 20);
}

TEST(BallLocator, PointsBetweenPolyhedronAndSphereGoToTheClosestBoundaryPoint) {
  const TetMesh m = ballmap::testing::radial_ball(6);
  // Points just inside the sphere over the centroids of boundary triangles are outside the
  // inscribed polyhedron; far points (radius 3) are located too.
  const RowMatrixX3i B = boundary_faces(m.T);
  RowMatrixX3d X(B.rows() + 50, 3);
  for (int f = 0; f < B.rows(); ++f)
    X.row(f) = (0.9999 * (m.V.row(B(f, 0)) + m.V.row(B(f, 1)) + m.V.row(B(f, 2))).normalized());
  X.bottomRows(50) = 3 * random_points(50, 1, 1, 2);
  const BallLocation fine = BallLocator(m, 40).locate(X), whole = BallLocator(m, 1).locate(X);
  EXPECT_EQ(fine.num_outside, X.rows());
  for (int i = 0; i < X.rows(); ++i) {
    ASSERT_TRUE(fine.outside[i]);
    EXPECT_GE(fine.bary.row(i).minCoeff(), -1e-12);
    EXPECT_NEAR(fine.bary.row(i).sum(), 1, 1e-12);
    // On a boundary triangle of its tet: the coordinate of one vertex is 0 and the other three
    // vertices form a boundary face.
    int zero = -1;
    for (int j = 0; j < 4; ++j)
      if (fine.bary(i, j) == 0) zero = j;
    ASSERT_GE(zero, 0);
    const Eigen::Vector3d x = X.row(i), y = located_point(m, fine, i);
    // No boundary vertex is closer than the located point, and the exhaustive search (one cell)
    // finds the same distance as the ring search.
    for (int f = 0; f < B.rows(); ++f)
      for (int c = 0; c < 3; ++c) EXPECT_LE((x - y).norm(), (x - m.V.row(B(f, c)).transpose()).norm() + 1e-15);
    EXPECT_NEAR((x - y).norm(), (x - located_point(m, whole, i)).norm(), 1e-14);
  }
  // A point over a triangle's centroid projects to that triangle's interior: x - y is its normal.
  for (int f = 0; f < B.rows(); ++f) {
    const Eigen::Vector3d a = m.V.row(B(f, 0)), b = m.V.row(B(f, 1)), c = m.V.row(B(f, 2));
    const Eigen::Vector3d n = (b - a).cross(c - a).normalized(), d = X.row(f).transpose() - located_point(m, fine, f);
    EXPECT_NEAR(std::abs(d.normalized().dot(n)), 1, 1e-9);
  }
}

TEST(BallLocator, ExtrapolationContinuesTheBoundaryTetsAffineMap) {
  const TetMesh m = ballmap::testing::radial_ball(6);
  const RowMatrixX3i B = boundary_faces(m.T);
  RowMatrixX3d X(B.rows() + 1, 3);
  for (int f = 0; f < B.rows(); ++f)
    X.row(f) = (0.9999 * (m.V.row(B(f, 0)) + m.V.row(B(f, 1)) + m.V.row(B(f, 2))).normalized());
  X.row(B.rows()) << 0.1, -0.2, 0.3;  // inside: left alone
  BallLocation loc = BallLocator(m).locate(X);
  const BallLocation clamped = loc;
  extrapolate_outside(m, X, loc);
  // Affine coordinates reproduce the point itself, so a linear function of the ball is
  // continued exactly; the opposite vertex's coordinate is negative (beyond the triangle).
  Eigen::MatrixXd linear(m.num_vertices(), 1);
  for (int v = 0; v < m.num_vertices(); ++v) linear(v, 0) = 2 * m.V(v, 0) - m.V(v, 1) + 0.5 * m.V(v, 2) + 1;
  const Eigen::MatrixXd values = barycentric_interpolate(m.T, loc, linear);
  for (int i = 0; i < B.rows(); ++i) {
    EXPECT_NEAR((located_point(m, loc, i) - X.row(i).transpose()).norm(), 0, 1e-14) << "point " << i;
    EXPECT_LT(loc.bary.row(i).minCoeff(), 0) << "point " << i;
    EXPECT_NEAR(loc.bary.row(i).sum(), 1, 1e-12);
    EXPECT_NEAR(values(i, 0), 2 * X(i, 0) - X(i, 1) + 0.5 * X(i, 2) + 1, 1e-13);
  }
  EXPECT_EQ(loc.bary.row(B.rows()), clamped.bary.row(B.rows()));
}

TEST(BallLocator, RejectsAnEmptyMesh) { EXPECT_THROW(BallLocator(TetMesh{}), std::invalid_argument); }
