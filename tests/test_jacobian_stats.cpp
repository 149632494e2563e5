// SPDX-License-Identifier: GPL-3.0-or-later
// Scaled Jacobian statistics of a spline volume: constant on an affine map; on a quadratic shear
// its minimum where the shear is largest and its first percentile at the Gauss node the weights give.
#include <cmath>

#include <Eigen/LU>
#include <gtest/gtest.h>

#include "ballmap/fit/gauss_legendre.h"
#include "ballmap/fit/jacobian_stats.h"

using namespace ballmap;

namespace {

constexpr double kBin = 1.0 / (1 << 13);  // the percentile's resolution

// x(u, v, w) = (u, v + a u², w) on [0, 1]³: degree 2, `elements` spans in u, one in v and w. The
// coefficients of u and u² are the blossoms (t_{i+1} + t_{i+2}) / 2 and t_{i+1} t_{i+2}.
Multipatch shear(double a, int elements) {
  const std::array<BSplineBasis, 3> b{BSplineBasis::uniform(2, elements), BSplineBasis::uniform(2, 1),
                                      BSplineBasis::uniform(2, 1)};
  const std::vector<double>& t = b[0].knots();
  Eigen::MatrixX3d P(b[0].count() * 9, 3);
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < b[0].count(); ++i)
        P.row(i + b[0].count() * (j + 3 * k)) << (t[i + 1] + t[i + 2]) / 2, j / 2.0 + a * t[i + 1] * t[i + 2], k / 2.0;
  Multipatch mp;
  mp.patches.emplace_back(b, P);
  return mp;
}

double shear_scaled(double a, double u) { return 1 / std::sqrt(1 + 4 * a * a * u * u); }

}  // namespace

TEST(JacobianStats, ScaledJacobianOfAnAffineMapIsConstant) {
  Eigen::Matrix3d A;
  A << 2, 0.5, -1, 0.1, 3, 0.2, -0.4, 0.3, 1.5;
  Multipatch mp = shear(0, 3);
  mp.patches[0].control = mp.patches[0].control * A.transpose();
  const double expected = A.determinant() / (A.col(0).norm() * A.col(1).norm() * A.col(2).norm());
  for (const JacobianStats& s : {gauss_jacobian_stats(mp, 3), node_jacobian_stats(mp)}) {
    EXPECT_NEAR(s.min_scaled, expected, 1e-12);
    EXPECT_NEAR(s.mean_scaled, expected, 1e-12);
    EXPECT_NEAR(s.p1_scaled, expected, kBin);
    EXPECT_GE(s.p1_scaled, expected);
  }
}

TEST(JacobianStats, ShearHasItsMinimumAndPercentileWhereTheShearIsLargest) {
  const double a = 2;
  const int elements = 32, n = 4;
  const Multipatch mp = shear(a, elements);
  const JacobianStats s = gauss_jacobian_stats(mp, n);
  // The Gauss nodes in u: the largest two, and the weight of each u node (v, w integrate to 1).
  Eigen::VectorXd x, w;
  gauss_legendre(n, 1 - 1.0 / elements, 1, x, w);
  EXPECT_NEAR(s.min_scaled, shear_scaled(a, x(n - 1)), 1e-12);
  EXPECT_EQ(s.min_scaled_at.patch, 0);
  EXPECT_NEAR(s.min_scaled_at.uvw.x(), x(n - 1), 1e-14);
  // 1 % of the volume: more than the last node's weight, less than the last two nodes'.
  ASSERT_LT(w(n - 1), 0.01);
  ASSERT_GT(w(n - 1) + w(n - 2), 0.01);
  EXPECT_NEAR(s.p1_scaled, shear_scaled(a, x(n - 2)), kBin);
  EXPECT_GT(s.p1_scaled, s.min_scaled + kBin);
  // On the nodes the minimum is at u = 1.
  const JacobianStats nodes = node_jacobian_stats(mp);
  EXPECT_NEAR(nodes.min_scaled, shear_scaled(a, 1), 1e-12);
  EXPECT_EQ(nodes.min_scaled_at.uvw.x(), 1.0);
}
