// SPDX-License-Identifier: GPL-3.0-or-later
// B-spline basis: partition of unity, derivatives against finite differences, polynomial
// reproduction, knot insertion that leaves the curve unchanged, and rejected input.
#include <cmath>
#include <random>

#include <Eigen/LU>
#include <gtest/gtest.h>

#include "ballmap/core/bspline_basis.h"

using ballmap::BSplineBasis;

namespace {

// A non-uniform open knot vector on [-1, 2], with a double interior knot (C^{p-2}) when p >= 2.
BSplineBasis nonuniform(int p) {
  std::vector<double> U(p + 1, -1.0);
  for (double u : {-0.7, -0.2, 0.1, 0.55, 0.6}) U.push_back(u);
  if (p >= 2) U.insert(U.begin() + p + 2, -0.2);
  U.insert(U.end(), p + 1, 2.0);
  return BSplineBasis(p, U);
}

std::vector<double> samples(const BSplineBasis& b, int n) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> t(b.lo(), b.hi());
  std::vector<double> s{b.lo(), b.hi()};
  for (double k : b.knots()) s.push_back(k);
  for (int i = 0; i < n; ++i) s.push_back(t(rng));
  return s;
}

}  // namespace

TEST(BSplineBasis, UniformKnotVector) {
  const BSplineBasis b = BSplineBasis::uniform(3, 4, 0, 2);
  const std::vector<double> U{0, 0, 0, 0, 0.5, 1, 1.5, 2, 2, 2, 2};
  EXPECT_EQ(b.knots(), U);
  EXPECT_EQ(b.count(), 7);
  EXPECT_EQ(b.breakpoints(), (std::vector<double>{0, 0.5, 1, 1.5, 2}));
}

TEST(BSplineBasis, SpanContainsParameter) {
  for (int p = 1; p <= 4; ++p) {
    const BSplineBasis b = nonuniform(p);
    const auto& U = b.knots();
    for (double t : samples(b, 200)) {
      const int i = b.span(t);
      ASSERT_GE(i, p);
      ASSERT_LE(i, b.count() - 1);
      ASSERT_LE(U[i], t);
      ASSERT_LT(U[i], U[i + 1]);  // never an empty span
      if (t < b.hi()) {
        ASSERT_LT(t, U[i + 1]);
      }
    }
    EXPECT_THROW(b.span(b.hi() + 1e-12), std::out_of_range);
    EXPECT_THROW(b.span(std::nan("")), std::out_of_range);
  }
}

TEST(BSplineBasis, PartitionOfUnityAndNonNegative) {
  for (int p = 1; p <= 5; ++p) {
    const BSplineBasis b = nonuniform(p);
    for (double t : samples(b, 300)) {
      const Eigen::VectorXd N = b.values(b.span(t), t);
      ASSERT_NEAR(N.sum(), 1.0, 1e-14) << "p=" << p << " t=" << t;
      ASSERT_GE(N.minCoeff(), -1e-15);
    }
  }
}

TEST(BSplineBasis, DerivativesRowZeroEqualsValues) {
  const BSplineBasis b = nonuniform(3);
  for (double t : samples(b, 50)) {
    const int i = b.span(t);
    EXPECT_LT((b.derivatives(i, t, 2).row(0).transpose() - b.values(i, t)).norm(), 1e-15);
  }
}

TEST(BSplineBasis, ValuesAndSlopesEqualTheDerivativesRows) {
  for (int p = 1; p <= 5; ++p) {
    const BSplineBasis b = nonuniform(p);
    for (double t : samples(b, 40)) {
      const int i = b.span(t);
      const Eigen::MatrixXd D = b.derivatives(i, t, 1);
      std::vector<double> value(p + 1), slope(p + 1);
      b.values_and_slopes(i, t, value.data(), slope.data());
      for (int r = 0; r <= p; ++r) {
        EXPECT_NEAR(value[r], D(0, r), 1e-14) << "p=" << p << " t=" << t;
        EXPECT_NEAR(slope[r], D(1, r), 1e-12 * (1 + std::abs(D(1, r)))) << "p=" << p << " t=" << t;
      }
    }
  }
  // Above the stack buffer's degree the same (on the heap).
  const BSplineBasis high = BSplineBasis::uniform(17, 3, -1, 2);
  std::vector<double> value(18), slope(18);
  for (double t : {-1.0, 0.3, 2.0}) {
    const int i = high.span(t);
    const Eigen::MatrixXd D = high.derivatives(i, t, 1);
    high.values_and_slopes(i, t, value.data(), slope.data());
    for (int r = 0; r <= 17; ++r) EXPECT_NEAR(slope[r], D(1, r), 1e-9 * (1 + std::abs(D(1, r))));
  }
}

TEST(BSplineBasis, DerivativesMatchFiniteDifferences) {
  // Compare the k-th derivative with a central difference of the (k-1)-th inside each span.
  for (int p = 1; p <= 4; ++p) {
    const BSplineBasis b = nonuniform(p);
    const auto& U = b.knots();
    std::mt19937 rng(3);
    for (int i = p; i < b.count(); ++i) {
      if (U[i] == U[i + 1]) continue;
      std::uniform_real_distribution<double> T(U[i] + 0.1 * (U[i + 1] - U[i]), U[i + 1] - 0.1 * (U[i + 1] - U[i]));
      for (int s = 0; s < 5; ++s) {
        const double t = T(rng), h = 1e-6;
        const Eigen::MatrixXd D = b.derivatives(i, t, p + 1), Dp = b.derivatives(i, t + h, p), Dm = b.derivatives(i, t - h, p);
        for (int k = 1; k <= p; ++k) {
          const Eigen::VectorXd fd = (Dp.row(k - 1) - Dm.row(k - 1)).transpose() / (2 * h);
          ASSERT_LT((D.row(k).transpose() - fd).norm(), 1e-5 * (1 + D.row(k).norm())) << "p=" << p << " k=" << k;
        }
        EXPECT_EQ(D.row(p + 1).norm(), 0.0);  // a degree-p polynomial has no (p+1)-th derivative
        EXPECT_NEAR(D.row(1).sum(), 0.0, 1e-10);  // derivative of the partition of unity
      }
    }
  }
}

TEST(BSplineBasis, GrevilleGivesLinearPrecision) {
  for (int p = 1; p <= 5; ++p) {
    const BSplineBasis b = nonuniform(p);
    const Eigen::VectorXd g = b.greville();
    EXPECT_EQ(g(0), b.lo());
    EXPECT_EQ(g(b.count() - 1), b.hi());
    for (double t : samples(b, 100)) {
      const int i = b.span(t);
      ASSERT_NEAR(b.values(i, t).dot(g.segment(i - p, p + 1)), t, 1e-13);
    }
  }
}

TEST(BSplineBasis, ReproducesPolynomialsUpToDegree) {
  // Every polynomial of degree <= p is in the spline space: fit t^q by interpolation at the
  // Greville points (a Schoenberg–Whitney set) and check it is exact everywhere.
  for (int p = 1; p <= 4; ++p) {
    const BSplineBasis b = nonuniform(p);
    const int n = b.count();
    const Eigen::VectorXd g = b.greville();
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
    for (int r = 0; r < n; ++r) A.block(r, b.span(g(r)) - p, 1, p + 1) = b.values(b.span(g(r)), g(r)).transpose();
    for (int q = 0; q <= p; ++q) {
      Eigen::VectorXd f(n);
      for (int r = 0; r < n; ++r) f(r) = std::pow(g(r), q);
      const Eigen::MatrixXd c = A.partialPivLu().solve(f);
      for (double t : samples(b, 100))
        ASSERT_NEAR(ballmap::curve_point(b, c, t)(0), std::pow(t, q), 1e-11) << "p=" << p << " q=" << q << " t=" << t;
    }
  }
}

TEST(BSplineBasis, KnotInsertionLeavesCurveUnchanged) {
  std::mt19937 rng(11);
  std::normal_distribution<double> z;
  for (int p = 1; p <= 4; ++p) {
    BSplineBasis b = nonuniform(p);
    const BSplineBasis original = b;
    Eigen::MatrixXd P(b.count(), 4);  // a curve in R⁴: insertion is dimension-generic
    for (int i = 0; i < P.size(); ++i) P.data()[i] = z(rng);
    const Eigen::MatrixXd P0 = P;
    // New knots, a repeat of an existing simple knot, and one inside the double knot's span.
    std::vector<double> inserted{0.3, 1.7, -0.95, 0.58};
    if (p >= 2) inserted.insert(inserted.end(), {0.3, 0.1});
    for (double t : inserted) {
      const int before = b.count();
      P = b.insert_knot(t, P);
      ASSERT_EQ(b.count(), before + 1);
      ASSERT_EQ(P.rows(), b.count());
    }
    EXPECT_TRUE(std::is_sorted(b.knots().begin(), b.knots().end()));
    for (double t : samples(original, 300))
      ASSERT_LT((ballmap::curve_point(b, P, t) - ballmap::curve_point(original, P0, t)).norm(), 1e-13) << "p=" << p;
  }
}

TEST(BSplineBasis, KnotInsertionRejectsBadKnots) {
  BSplineBasis b = nonuniform(2);  // -0.2 is already a double knot = degree
  const Eigen::MatrixXd P = Eigen::MatrixXd::Zero(b.count(), 3);
  EXPECT_THROW(b.insert_knot(-0.2, P), std::invalid_argument);
  EXPECT_THROW(b.insert_knot(b.lo(), P), std::invalid_argument);
  EXPECT_THROW(b.insert_knot(3.0, P), std::invalid_argument);
  EXPECT_THROW(b.insert_knot(0.3, Eigen::MatrixXd::Zero(b.count() - 1, 3)), std::invalid_argument);
  EXPECT_EQ(b.count(), nonuniform(2).count());  // a rejected insertion changes nothing
}

TEST(BSplineBasis, RejectsMalformedKnotVectors) {
  EXPECT_THROW(BSplineBasis(2, {0, 0, 1, 1, 1}), std::invalid_argument);           // not open at the start
  EXPECT_THROW(BSplineBasis(2, {0, 0, 0, 0.7, 0.5, 1, 1, 1}), std::invalid_argument);  // decreasing
  EXPECT_THROW(BSplineBasis(2, {0, 0, 0, 0.5, 0.5, 0.5, 1, 1, 1}), std::invalid_argument);  // multiplicity > p
  EXPECT_THROW(BSplineBasis(0, {0, 1}), std::invalid_argument);
  EXPECT_THROW(BSplineBasis(1, {1, 1, 1, 1}), std::invalid_argument);  // empty domain
  EXPECT_THROW(BSplineBasis::uniform(2, 0), std::invalid_argument);
}
