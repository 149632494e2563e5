// SPDX-License-Identifier: GPL-3.0-or-later
// Point location in a ball mesh: tet centroids, random points, exact linear interpolation, and
// points beyond the polyhedron located on its boundary, and the radial pull of the ball onto it.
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

TEST(BallLocator, RadialPullMapsTheSphereOntoThePolyhedronMonotonically) {
  const TetMesh m = ballmap::testing::radial_ball(6);
  const BallLocator locator(m);
  const RowMatrixX3i B = boundary_faces(m.T);
  // Rays through the boundary triangles' centroids, sampled from the centre to the sphere.
  constexpr int steps = 200;
  RowMatrixX3d X(B.rows() * (steps + 1), 3);
  for (int f = 0; f < B.rows(); ++f) {
    const Eigen::Vector3d w = (m.V.row(B(f, 0)) + m.V.row(B(f, 1)) + m.V.row(B(f, 2))).normalized();
    for (int s = 0; s <= steps; ++s) X.row(f * (steps + 1) + s) = (w * s / steps).transpose();
  }
  std::vector<char> gap;
  const RowMatrixX3d Y = locator.pull_onto_polyhedron(X, &gap);
  const BallLocation loc = locator.locate(Y);
  double widest = 0;
  for (int f = 0; f < B.rows(); ++f) {
    const Eigen::Vector3d a = m.V.row(B(f, 0)), b = m.V.row(B(f, 1)), c = m.V.row(B(f, 2));
    const Eigen::Vector3d n = (b - a).cross(c - a).normalized();
    widest = std::max(widest, 1 - std::abs(n.dot(a)));
    for (int s = 0; s <= steps; ++s) {
      const int i = f * (steps + 1) + s;
      const Eigen::Vector3d x = X.row(i), y = Y.row(i);
      if (s > 0) {
        EXPECT_NEAR(x.normalized().dot(y.normalized()), 1, 1e-12) << "stays on its ray";
        EXPECT_GT(y.norm(), Y.row(i - 1).norm()) << "triangle " << f << " step " << s;
      }
      EXPECT_FALSE(loc.outside[i]) << "the pulled point lies in the mesh: triangle " << f << " step " << s;
    }
    // The sphere point lands on its triangle's plane; the gap was the centroid's distance to it.
    const Eigen::Vector3d end = Y.row(f * (steps + 1) + steps);
    EXPECT_NEAR(n.dot(end - a), 0, 1e-14);
    EXPECT_TRUE(gap[f * (steps + 1) + steps]);
  }
  // Points deeper than the layer w = max(0.1, 4 g) are left alone.
  const double w = std::max(0.1, 4 * widest);
  ASSERT_LT(w, 1);
  for (int i = 0; i < X.rows(); ++i)
    if (X.row(i).norm() < 1 - w) {
      EXPECT_EQ(Y.row(i), X.row(i)) << "point " << i;
    }
  // A point beyond the sphere is refused.
  RowMatrixX3d far(1, 3);
  far << 0, 0, 1.01;
  EXPECT_THROW(locator.pull_onto_polyhedron(far), std::invalid_argument);
}

TEST(BallLocator, RejectsAnEmptyMesh) { EXPECT_THROW(BallLocator(TetMesh{}), std::invalid_argument); }
