// SPDX-License-Identifier: GPL-3.0-or-later
// certify_jacobian and jacobian_nodes: the nodes of every element, a constant det J bounded
// exactly, the exact ball proved positive, a fold between all the sampled points found and, with
// its points, removed by untangle_spline.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/LU>

#include "ballmap/fit/cubed_sphere.h"
#include "ballmap/fit/jacobian_certificate.h"
#include "ballmap/fit/jacobian_stats.h"
#include "ballmap/fit/spline_quality.h"
#include "ballmap/fit/spline_untangle.h"
#include "test_pushed_ball.h"

namespace ballmap {
namespace {

TEST(JacobianNodes, ChebyshevLobattoNodesOfEveryElement) {
  const BSplineBasis b(3, {0, 0, 0, 0, 0.25, 0.5, 1, 1, 1, 1});
  const std::vector<double> t = jacobian_nodes(b);  // 3p - 1 = 8 intervals per element
  ASSERT_EQ(t.size(), 3u * 8 + 1);
  for (int e = 0; e < 3; ++e) {
    const double lo = b.breakpoints()[e], hi = b.breakpoints()[e + 1];
    EXPECT_EQ(t[8 * e], lo);
    EXPECT_EQ(t[8 * e + 8], hi);
    EXPECT_NEAR(t[8 * e + 4], 0.5 * (lo + hi), 1e-15);           // cos(π/2) = 0
    EXPECT_NEAR(t[8 * e + 2], lo + (hi - lo) * (1 - std::sqrt(0.5)) / 2, 1e-15);  // cos(π/4)
  }
  EXPECT_TRUE(std::is_sorted(t.begin(), t.end()));
  EXPECT_EQ(jacobian_nodes(b, 2).size(), 7u);
  EXPECT_THROW(jacobian_nodes(b, -1), std::invalid_argument);
}

// One cubic Bézier patch on [0,1]³: x = (f(u), v, w) with f' the quadratic (u - 0.45)² - δ, so
// det J = f'(u).
Multipatch patch_with_slope(double delta) {
  const auto g = [&](double u) { return (u - 0.45) * (u - 0.45) - delta; };
  // f' = 3 Σ (P_{i+1} - P_i) B_i² with the Bernstein coefficients b of g.
  const double b0 = g(0), b2 = g(1), b1 = (4 * g(0.5) - b0 - b2) / 2;
  const double P[4] = {0, b0 / 3, b0 / 3 + b1 / 3, b0 / 3 + b1 / 3 + b2 / 3};
  const BSplineBasis basis = BSplineBasis::uniform(3, 1);
  Eigen::Matrix<double, Eigen::Dynamic, 3> control(64, 3);
  for (int k = 0; k < 4; ++k)
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 4; ++i) control.row(i + 4 * (j + 4 * k)) << P[i], j / 3.0, k / 3.0;
  return build_multipatch({TensorVolume({basis, basis, basis}, control)});
}

TEST(JacobianCertificate, BoundsAPositiveDeterminantFromBelow) {
  // det J = (u - 0.45)² + 0.01 > 0, smallest 0.01 at u = 0.45 (not a node).
  const JacobianCertificate c = certify_jacobian(patch_with_slope(-0.01));
  EXPECT_EQ(c.elements, 1);
  EXPECT_TRUE(c.positive());
  EXPECT_GT(c.lower_bound, 0);
  EXPECT_LE(c.lower_bound, 0.01);
  EXPECT_GT(c.min_det, 0.01);  // the nodes miss the minimum, the bound does not
}

TEST(JacobianCertificate, AConstantDeterminantIsItsOwnBound) {
  Multipatch ball = cubed_sphere_ball(2, 2);
  Multipatch affine = ball;
  Eigen::Matrix3d A;
  A << 2, 0.3, 0, 0, 1, -0.2, 0.1, 0, 0.5;
  for (TensorVolume& V : affine.patches) V.control = V.control * A.transpose();
  // det J of each patch is det A times the ball patch's: proved positive, and the inner cube's
  // (constant: 1 on [-1/2, 1/2]³ times det A) bound is exact.
  Multipatch cube = build_multipatch({affine.patches[0]});
  const JacobianCertificate c = certify_jacobian(cube);
  EXPECT_TRUE(c.positive());
  EXPECT_NEAR(c.lower_bound, A.determinant(), 1e-12);
  EXPECT_TRUE(certify_jacobian(affine).positive());
  EXPECT_TRUE(certify_jacobian(cubed_sphere_ball(3, 4)).positive());
}

TEST(JacobianCertificate, FindsAFoldBetweenEverySampledPoint) {
  // det J = (u - 0.45)² - 4·10⁻⁴ < 0 on (0.43, 0.47), which holds no Gauss point (5 per element)
  // and no node of the element (0.309, 0.5): spline_quality's grids see det J > 0 everywhere.
  const Multipatch fit = patch_with_slope(4e-4);
  const SplineQuality q = spline_quality(fit, fit, 1);
  EXPECT_EQ(q.gauss.nonpositive, 0);
  EXPECT_EQ(q.nodes.nonpositive, 0);
  EXPECT_EQ(q.certificate.negative, 1);
  EXPECT_EQ(q.certificate.certified, 0);
  EXPECT_LT(q.certificate.lower_bound, -4e-4);
  EXPECT_LT(q.certificate.min_det, 0);
  EXPECT_NEAR(q.certificate.min_uvw.x(), 0.45, 0.02);
  EXPECT_EQ(q.folds(), 1);
  // Without subdivision it cannot tell.
  const JacobianCertificate shallow = certify_jacobian(fit, 0);
  EXPECT_EQ(shallow.uncertain, 1);
  EXPECT_FALSE(shallow.positive());
}

// One cubic element x = ((u - a)³/3, v, w), a = 1/3: det J = (u - a)² >= 0 touches 0 on the plane
// u = a, which no node of any subdivision meets, so the boxes on it are never proved and never
// refuted; at depth 12 there are ~4¹² of them. The budget of boxes per element stops the search:
// the element is uncertain, its bound still a lower bound of det J (<= 0), and det J > 0 at every
// node examined.
TEST(JacobianCertificate, AnElementWhereDetJTouchesZeroStaysUncertainAtABoundedCost) {
  const double a = 1.0 / 3;
  const BSplineBasis b = BSplineBasis::uniform(3, 1);
  const double f0 = -a * a * a / 3, f1 = (1 - a) * (1 - a) * (1 - a) / 3;  // f(0), f(1); f' = (u - a)²
  const double x[4] = {f0, f0 + a * a / 3, f1 - (1 - a) * (1 - a) / 3, f1};  // Bernstein coefficients of f
  Eigen::Matrix<double, Eigen::Dynamic, 3> control(64, 3);
  for (int k = 0; k < 4; ++k)
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 4; ++i) control.row(i + 4 * (j + 4 * k)) << x[i], j / 3.0, k / 3.0;
  Multipatch mp;
  mp.patches.emplace_back(std::array<BSplineBasis, 3>{b, b, b}, control);
  ASSERT_NEAR(mp.patches[0].jacobian(Eigen::Vector3d(0.8, 0.3, 0.6)).determinant(), (0.8 - a) * (0.8 - a), 1e-14);
  const JacobianCertificate c = certify_jacobian(mp, 12);
  EXPECT_EQ(c.uncertain, 1);
  EXPECT_EQ(c.negative, 0);
  EXPECT_LE(c.lower_bound, 0);
  EXPECT_GT(c.min_det, 0);
  EXPECT_NEAR(c.min_uvw.x(), a, 0.01);
}

// As the push grows, det J first turns negative between the nodes (where its minimum is): the
// push found by bisection has det J > 0 at every check point and an element proved negative.
// untangle_spline sees that fold only through the certificate's points: without them the spline
// is returned untouched; with them in the node grid the fold is found and removed, and the
// certificate then proves det J > 0 everywhere (also by untangle_between_nodes).
TEST(JacobianCertificate, ItsPointsLetTheUntanglingRemoveAFoldBetweenTheNodes) {
  const Multipatch ball = cubed_sphere_ball(3, 4);
  double valid = 0, folded = 8;  // det J > 0 at every check point / not
  ASSERT_GT(spline_quality(pushed_ball(4, 3, folded), ball, 1).nodes.nonpositive, 0);
  Multipatch fit;
  for (int i = 0; i < 60; ++i) {
    const double t = 0.5 * (valid + folded);
    const SplineQuality q = spline_quality(pushed_ball(4, 3, t), ball, 1);
    if (q.gauss.nonpositive + q.nodes.nonpositive > 0) {
      folded = t;
    } else if (q.certificate.negative > 0) {
      fit = pushed_ball(4, 3, t);
      break;
    } else {
      valid = t;
    }
  }
  ASSERT_FALSE(fit.patches.empty()) << "no push between " << valid << " and " << folded << " folds between the nodes only";
  const Multipatch before = fit;
  // untangle_between_nodes does the same from spline_quality's certificate, and updates it.
  Multipatch repaired = fit;
  SplineQuality quality = spline_quality(repaired, ball, 1);
  const CertificateRepairResult repair = untangle_between_nodes(repaired, ball, 1, quality);
  EXPECT_GE(repair.rounds, 1);
  EXPECT_GT(repair.negative_before, 0);
  EXPECT_EQ(repair.negative_after, 0);
  EXPECT_TRUE(quality.certificate.positive());
  EXPECT_EQ(quality.folds(), 0);
  const SplineUntangleResult blind = untangle_spline(fit, ball);
  EXPECT_EQ(blind.nonpositive_before + blind.node_nonpositive_before, 0);
  EXPECT_TRUE(fit.patches[0].control == before.patches[0].control);
  const JacobianCertificate c = certify_jacobian(fit);
  ASSERT_GT(c.negative_points.size(), 0u);
  const SplineUntangleResult r = untangle_spline(fit, ball, 0, 0, kUntangleWork, c.negative_points);
  EXPECT_GT(r.node_nonpositive_before, 0);
  EXPECT_TRUE(r.success);
  EXPECT_TRUE(certify_jacobian(fit).positive());
}

}  // namespace
}  // namespace ballmap
