// SPDX-License-Identifier: GPL-3.0-or-later
// Tensor-product B-spline volume: affine maps reproduced exactly, the Jacobian against finite
// differences, knot insertion and uniform refinement that leave the geometry unchanged.
#include <random>

#include <gtest/gtest.h>

#include "ballmap/core/tensor_volume.h"

using ballmap::BSplineBasis;
using ballmap::TensorVolume;

namespace {

std::array<BSplineBasis, 3> test_bases() {
  return {BSplineBasis::uniform(2, 3), BSplineBasis(3, {0, 0, 0, 0, 0.2, 0.7, 0.7, 1, 1, 1, 1}),
          BSplineBasis::uniform(1, 2, -1, 1)};
}

TensorVolume random_volume(unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> z;
  const auto b = test_bases();
  Eigen::Matrix<double, Eigen::Dynamic, 3> P(b[0].count() * b[1].count() * b[2].count(), 3);
  for (int i = 0; i < P.size(); ++i) P.data()[i] = z(rng);
  return TensorVolume(b, P);
}

std::vector<Eigen::Vector3d> random_params(const TensorVolume& V, int n) {
  std::mt19937 rng(5);
  std::vector<Eigen::Vector3d> s;
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3d x;
    for (int d = 0; d < 3; ++d) x(d) = std::uniform_real_distribution<double>(V.bases[d].lo(), V.bases[d].hi())(rng);
    s.push_back(x);
  }
  s.push_back({V.bases[0].hi(), V.bases[1].lo(), V.bases[2].hi()});  // a corner
  return s;
}

}  // namespace

TEST(TensorVolume, IndexIsUFastest) {
  const TensorVolume V = random_volume(1);
  EXPECT_EQ(V.index(1, 0, 0), 1);
  EXPECT_EQ(V.index(0, 1, 0), V.count(0));
  EXPECT_EQ(V.index(0, 0, 1), V.count(0) * V.count(1));
  EXPECT_EQ(V.index(V.count(0) - 1, V.count(1) - 1, V.count(2) - 1), V.control.rows() - 1);
  // The corner (hi, lo, lo) interpolates control point (n_u - 1, 0, 0).
  const Eigen::Vector3d corner(V.bases[0].hi(), V.bases[1].lo(), V.bases[2].lo());
  EXPECT_EQ((V.point(corner) - V.control.row(V.count(0) - 1).transpose()).norm(), 0.0);
}

TEST(TensorVolume, ReproducesAffineMapExactly) {
  // Control points A·greville + b give x(u) = A u + b, with Jacobian A.
  const auto b = test_bases();
  Eigen::Matrix3d A;
  A << 2, 0.5, -1, 0.1, 3, 0.2, -0.4, 0.3, 1.5;
  const Eigen::Vector3d c(0.3, -2, 1);
  const Eigen::VectorXd gu = b[0].greville(), gv = b[1].greville(), gw = b[2].greville();
  Eigen::Matrix<double, Eigen::Dynamic, 3> P(gu.size() * gv.size() * gw.size(), 3);
  for (int k = 0; k < gw.size(); ++k)
    for (int j = 0; j < gv.size(); ++j)
      for (int i = 0; i < gu.size(); ++i)
        P.row(i + gu.size() * (j + gv.size() * k)) = (A * Eigen::Vector3d(gu(i), gv(j), gw(k)) + c).transpose();
  const TensorVolume V(b, P);
  for (const Eigen::Vector3d& x : random_params(V, 200)) {
    Eigen::Vector3d y;
    const Eigen::Matrix3d J = V.jacobian(x, &y);
    ASSERT_LT((y - (A * x + c)).norm(), 1e-14);
    ASSERT_LT((J - A).norm(), 1e-13);
  }
}

TEST(TensorVolume, JacobianMatchesFiniteDifferences) {
  const TensorVolume V = random_volume(2);
  std::mt19937 rng(9);
  for (int s = 0; s < 100; ++s) {
    // Stay inside one span per direction so the central difference is of a polynomial.
    Eigen::Vector3d x;
    for (int d = 0; d < 3; ++d) {
      const auto bp = V.bases[d].breakpoints();
      const int e = std::uniform_int_distribution<int>(0, static_cast<int>(bp.size()) - 2)(rng);
      x(d) = bp[e] + std::uniform_real_distribution<double>(0.1, 0.9)(rng) * (bp[e + 1] - bp[e]);
    }
    const Eigen::Matrix3d J = V.jacobian(x);
    const double h = 1e-6;
    for (int d = 0; d < 3; ++d) {
      const Eigen::Vector3d e = h * Eigen::Vector3d::Unit(d);
      const Eigen::Vector3d fd = (V.point(x + e) - V.point(x - e)) / (2 * h);
      ASSERT_LT((J.col(d) - fd).norm(), 1e-6 * (1 + J.col(d).norm())) << "direction " << d;
    }
  }
}

TEST(TensorVolume, GridJacobiansEqualThePointwiseOnes) {
  const TensorVolume V = random_volume(4);
  std::array<std::vector<double>, 3> grid;
  std::mt19937 rng(11);
  for (int d = 0; d < 3; ++d) {
    grid[d] = {V.bases[d].hi(), V.bases[d].lo()};  // the ends, in any order, and the knots
    for (const double k : V.bases[d].breakpoints()) grid[d].push_back(k);
    for (int i = 0; i < 4 + d; ++i)
      grid[d].push_back(std::uniform_real_distribution<double>(V.bases[d].lo(), V.bases[d].hi())(rng));
  }
  size_t visited = 0;
  V.for_each_grid_jacobian(grid, [&](int i, int j, int k, const Eigen::Matrix3d& J) {
    const Eigen::Matrix3d expected = V.jacobian(Eigen::Vector3d(grid[0][i], grid[1][j], grid[2][k]));
    EXPECT_LT((J - expected).norm(), 1e-12 * (1 + expected.norm())) << i << " " << j << " " << k;
    EXPECT_EQ(static_cast<size_t>(i + grid[0].size() * (j + grid[1].size() * k)), visited);  // i fastest
    ++visited;
  });
  EXPECT_EQ(visited, grid[0].size() * grid[1].size() * grid[2].size());
}

TEST(TensorVolume, KnotInsertionLeavesGeometryUnchanged) {
  const TensorVolume V0 = random_volume(3);
  TensorVolume V = V0;
  V.insert_knot(0, 0.5);
  V.insert_knot(1, 0.7);  // raises a double knot to triple = degree 3
  V.insert_knot(2, 0.25);
  EXPECT_EQ(V.count(0), V0.count(0) + 1);
  EXPECT_EQ(V.count(1), V0.count(1) + 1);
  EXPECT_EQ(V.count(2), V0.count(2) + 1);
  EXPECT_THROW(V.insert_knot(1, 0.7), std::invalid_argument);
  EXPECT_THROW(V.insert_knot(3, 0.5), std::invalid_argument);
  for (const Eigen::Vector3d& x : random_params(V0, 300)) {
    ASSERT_LT((V.point(x) - V0.point(x)).norm(), 1e-13);
    ASSERT_LT((V.jacobian(x) - V0.jacobian(x)).norm(), 1e-11);
  }
}

TEST(TensorVolume, UniformRefinementHalvesElementsAndKeepsGeometry) {
  const TensorVolume V0 = random_volume(4);
  TensorVolume V = V0;
  V.refine_uniform();
  V.refine_uniform(0);
  for (int d = 0; d < 3; ++d) {
    const size_t e0 = V0.bases[d].breakpoints().size() - 1, e = V.bases[d].breakpoints().size() - 1;
    EXPECT_EQ(e, (d == 0 ? 4 : 2) * e0) << "direction " << d;
  }
  for (const Eigen::Vector3d& x : random_params(V0, 300)) ASSERT_LT((V.point(x) - V0.point(x)).norm(), 1e-13);
}

TEST(TensorVolume, RejectsWrongControlCount) {
  EXPECT_THROW(TensorVolume(test_bases(), Eigen::Matrix<double, Eigen::Dynamic, 3>::Zero(5, 3)), std::invalid_argument);
}
