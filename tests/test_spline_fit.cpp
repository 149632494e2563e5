// SPDX-License-Identifier: GPL-3.0-or-later
// Spline fitting of the inverse map: convergence rate of the least-squares fit, exact
// reproduction of the spline space, linearity in the source, conforming interfaces, det J > 0.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <set>

#include "ballmap/core/geometry.h"
#include "ballmap/fit/cubed_sphere.h"
#include "ballmap/fit/spline_fit.h"
#include "ballmap/fit/spline_quality.h"
#include "test_ball_mesh.h"

using namespace ballmap;

namespace {

// Max over an m³ uniform grid of every patch of |fit(ξ) - exact(patch, ξ)|.
template <class Exact>
double max_error(const Multipatch& fit, const Exact& exact, int m = 21) {
  double e = 0;
  for (int k = 0; k < static_cast<int>(fit.patches.size()); ++k)
    for (int c = 0; c < m; ++c)
      for (int b = 0; b < m; ++b)
        for (int a = 0; a < m; ++a) {
          const Eigen::Vector3d uvw(a / (m - 1.0), b / (m - 1.0), c / (m - 1.0));
          e = std::max(e, (fit.patches[k].point(uvw) - exact(k, uvw)).norm());
        }
  return e;
}

// The least-squares fit (λ = 0) of exact samples of the seven-patch ball map on `net`.
Multipatch fit_exact_ball(const Multipatch& net, int p, double smoothing = 0, double smoothing_span = 0,
                          const ElementFactors& element_smoothing = {}) {
  Eigen::VectorXi patch;
  RowMatrixX3d uvw;
  Eigen::VectorXd w;
  fit_sample_points(net, p + 1, patch, uvw, w);
  RowMatrixX3d Y(patch.size(), 3);
  for (int s = 0; s < patch.size(); ++s) Y.row(s) = cubed_sphere_map(patch(s), uvw.row(s).transpose()).transpose();
  return fit_least_squares(net, p + 1, Y, smoothing, nullptr, smoothing_span, element_smoothing);
}
Multipatch fit_exact_ball(int p, int n, double smoothing = 0) { return fit_exact_ball(cubed_sphere_ball(p, n), p, smoothing); }

// Distinct control points of the seven-patch ball net (interface points are bit-identical).
int distinct_control_points(const Multipatch& net) {
  std::set<std::array<double, 3>> points;
  for (const TensorVolume& V : net.patches)
    for (int r = 0; r < V.control.rows(); ++r) points.insert({V.control(r, 0), V.control(r, 1), V.control(r, 2)});
  return static_cast<int>(points.size());
}

}  // namespace

TEST(SplineFit, LeastSquaresErrorFallsAtRatePPlusOne) {
  for (int p : {2, 3}) {
    std::vector<double> err;
    for (int n : {2, 4, 8}) err.push_back(max_error(fit_exact_ball(p, n), [](int k, const Eigen::Vector3d& x) {
      return cubed_sphere_map(k, x);
    }));
    for (size_t l = 1; l < err.size(); ++l) {
      const double rate = std::log2(err[l - 1] / err[l]);
      std::printf("p=%d level %zu: max error %.3e, rate %.2f\n", p, l, err[l], rate);
      EXPECT_GE(rate, p + 1 - 0.5);
    }
  }
}

TEST(SplineFit, ReproducesSplinesOfTheSpaceAndTheirAffineImages) {
  // Samples of the spline ball itself (and of an affine image) are fitted exactly when λ = 0, up to
  // round-off amplified by the condition number of the tensor-product mass matrix (~1e6 for p = 3).
  const Multipatch net = cubed_sphere_ball(3, 3);
  Eigen::VectorXi patch;
  RowMatrixX3d uvw;
  Eigen::VectorXd w;
  fit_sample_points(net, 5, patch, uvw, w);
  Eigen::Matrix3d A;
  A << 3, 0.2, 0, -0.4, 1, 0.1, 0.3, 0, 0.5;
  const Eigen::Vector3d b(10, -2, 4);
  RowMatrixX3d Y(patch.size(), 3);
  for (int s = 0; s < patch.size(); ++s) Y.row(s) = (A * net.patches[patch(s)].point(uvw.row(s).transpose()) + b).transpose();
  Eigen::VectorXd residuals;
  const Multipatch fit = fit_least_squares(net, 5, Y, 0, &residuals);
  EXPECT_LT(residuals.maxCoeff(), 1e-11);
  for (size_t k = 0; k < fit.patches.size(); ++k) {
    const RowMatrixX3d expected = (net.patches[k].control * A.transpose()).rowwise() + b.transpose();
    EXPECT_LT((fit.patches[k].control - expected).cwiseAbs().maxCoeff(), 1e-9);
  }
}

TEST(SplineFit, SmoothingBiasGrowsAsSqrtLambda) {
  // The curvature penalty has natural boundary conditions (D²x = 0 on every patch side), so it
  // bends the fit in boundary layers of width λ^(1/4): the bias is about c·√λ·|D²x|, c ≈ 4.5 here.
  const auto exact = [](int k, const Eigen::Vector3d& x) { return cubed_sphere_map(k, x); };
  const double plain = max_error(fit_exact_ball(3, 4), exact);
  EXPECT_LT(max_error(fit_exact_ball(3, 4, 1e-10), exact), 1.05 * plain);
  for (double lambda : {1e-6, 1e-4}) {
    const double bias = max_error(fit_exact_ball(3, 4, lambda), exact);
    EXPECT_GT(bias, 2 * std::sqrt(lambda));
    EXPECT_LT(bias, 8 * std::sqrt(lambda));
  }
}

TEST(SplineFit, SmoothingSpanScalesThePenaltyAsTheFourthPowerOfTheElementSize) {
  // On the uniform 4-element layout, span 1/4 is the plain penalty; on elements of half that span
  // each direction weighs (1/2)^(4/3), the element 1/16: λ at span 1/4 is λ/16 unscaled.
  const Multipatch coarse = cubed_sphere_ball(3, 4), fine = cubed_sphere_ball(3, 8);
  const auto difference = [&](const Multipatch& a, const Multipatch& b) {
    return max_error(a, [&](int k, const Eigen::Vector3d& x) { return b.patches[k].point(x); });
  };
  EXPECT_LT(difference(fit_exact_ball(coarse, 3, 1e-4, 0.25), fit_exact_ball(coarse, 3, 1e-4)), 1e-12);
  EXPECT_LT(difference(fit_exact_ball(fine, 3, 1e-4, 0.25), fit_exact_ball(fine, 3, 1e-4 / 16)), 1e-12);
  // ... and that is not the unscaled λ: the bias differs by far more than round-off.
  EXPECT_GT(difference(fit_exact_ball(fine, 3, 1e-4, 0.25), fit_exact_ball(fine, 3, 1e-4)), 1e-4);
}

TEST(SplineFit, ElementSmoothingFactorsScaleThePenaltyElementByElement) {
  // On graded knot lines with the span scaling: the factor f on every element is λ·f, 1 on every
  // element is λ; f on some elements lies between, and changes the fit most on those elements.
  CubedSphereKnots knots = CubedSphereKnots::uniform(4);
  for (std::vector<double>& axis : knots.axes) axis.insert(axis.begin() + 1, 0.5 * (axis[0] + axis[1]));
  const Multipatch net = cubed_sphere_ball(3, knots);
  const auto elements = [&](int p) {
    int n = 1;
    for (const BSplineBasis& b : net.patches[p].bases) n *= static_cast<int>(b.breakpoints().size()) - 1;
    return n;
  };
  ElementFactors ones(net.patches.size()), tens(net.patches.size()), some(net.patches.size());
  for (size_t p = 0; p < net.patches.size(); ++p) {
    ones[p].assign(elements(p), 1.0), tens[p].assign(elements(p), 10.0), some[p].assign(elements(p), 1.0);
  }
  some[3][0] = 1e4;  // the corner element of patch 3 (u = v = w = 0)
  const auto difference = [&](const Multipatch& a, const Multipatch& b, int only = -1) {
    double e = 0;
    for (int k = 0; k < static_cast<int>(a.patches.size()); ++k)
      if (only < 0 || k == only) e = std::max(e, (a.patches[k].control - b.patches[k].control).cwiseAbs().maxCoeff());
    return e;
  };
  const double lambda = 1e-3;
  const Multipatch plain = fit_exact_ball(net, 3, lambda, 0.25);
  EXPECT_LT(difference(fit_exact_ball(net, 3, lambda, 0.25, ones), plain), 1e-12);
  EXPECT_LT(difference(fit_exact_ball(net, 3, lambda, 0.25, tens), fit_exact_ball(net, 3, 10 * lambda, 0.25)), 1e-12);
  const Multipatch local = fit_exact_ball(net, 3, lambda, 0.25, some);
  EXPECT_GT(difference(local, plain), 1e-4);
  // The corner's control point moves; the shell on the far side of the ball (patch 3 is the +y
  // shell, 4 the -y one) hardly does.
  EXPECT_GT(std::abs(local.patches[3].control(0, 0) - plain.patches[3].control(0, 0)) +
                std::abs(local.patches[3].control(0, 1) - plain.patches[3].control(0, 1)) +
                std::abs(local.patches[3].control(0, 2) - plain.patches[3].control(0, 2)),
            1e-4);
  EXPECT_LT(difference(local, plain, 4), 1e-2 * difference(local, plain));
  EXPECT_THROW(fit_exact_ball(net, 3, lambda, 0.25, ElementFactors(2)), std::invalid_argument);
  some[3][0] = 0.5;
  EXPECT_THROW(fit_exact_ball(net, 3, lambda, 0.25, some), std::invalid_argument);
}

TEST(SplineFit, InverseMapOfIdentityAndAffineSource) {
  const TetMesh ball = ballmap::testing::radial_ball(8);
  FitOptions o;
  o.elements = 4;
  o.samples = 6;  // reaches into the sphere-polyhedron gap
  FitStats stats;
  const Multipatch id = fit_inverse_map(ball, ball.V, o, &stats);
  EXPECT_EQ(stats.samples, 7L * 24 * 24 * 24);
  EXPECT_GT(stats.outside, 0);
  EXPECT_EQ(stats.control_points, distinct_control_points(cubed_sphere_ball(3, 4)));
  std::printf("identity: %ld samples, %ld outside, rms %.2e max %.2e, %.3f s\n", stats.samples, stats.outside,
              stats.rms_residual_rel, stats.max_residual_rel, stats.seconds);
  // The samples are exact inside the polyhedron and off by at most the sphere-polyhedron gap
  // (about (h/2)² for boundary edges of length h <= 0.4) outside it.
  const double err = max_error(id, [](int k, const Eigen::Vector3d& x) { return cubed_sphere_map(k, x); });
  std::printf("identity fit: max error to the ball map %.2e\n", err);
  EXPECT_LT(err, 0.04);

  // Interfaces conform bit for bit: the topology is found again with tolerance 0.
  const Multipatch again = build_multipatch(id.patches);
  EXPECT_EQ(again.interfaces.size(), 18u);
  EXPECT_EQ(again.boundary.size(), 6u);

  const SplineQuality q = spline_quality(id, ball_layout(BallLayout::seven, 3, 4), total_volume(ball));
  std::printf("identity quality: min det %.3e, min scaled %.3f mean %.3f, volume error %.2e, det ratio cv %.2e\n",
              q.gauss.min_det, q.nodes.min_scaled, q.nodes.mean_scaled, q.volume_error_rel, q.det_ratio_cv);
  EXPECT_EQ(q.gauss.nonpositive, 0);
  EXPECT_EQ(q.nodes.nonpositive, 0);
  EXPECT_GT(q.nodes.min_scaled, 0.3);
  // The samples between polyhedron and sphere are projected onto the polyhedron: the volume lies
  // between the polyhedron's and the ball's.
  const double ball_volume = 4 * std::numbers::pi / 3;
  EXPECT_GT(q.volume_error_rel, 0);
  EXPECT_LT(q.gauss.volume, ball_volume);
  EXPECT_LT(q.det_ratio_cv, 0.05);

  // Least squares is linear: the fit of A x + b is A (fit of x) + b.
  Eigen::Matrix3d A;
  A << 2, 0.5, 0, 0, 1, -0.3, 0.2, 0, 0.7;
  const Eigen::Vector3d b(5, -1, 2);
  const Multipatch ellipsoid = fit_inverse_map(ball, (ball.V * A.transpose()).rowwise() + b.transpose(), o);
  for (size_t k = 0; k < id.patches.size(); ++k) {
    const RowMatrixX3d expected = (id.patches[k].control * A.transpose()).rowwise() + b.transpose();
    EXPECT_LT((ellipsoid.patches[k].control - expected).cwiseAbs().maxCoeff(), 1e-10);
  }
}

TEST(SplineQuality, ExactBallFitAndAFoldedPatch) {
  const Multipatch ball = cubed_sphere_ball(3, 4);
  Multipatch fit = fit_exact_ball(3, 4);
  const double volume = 4 * std::numbers::pi / 3;
  const SplineQuality q = spline_quality(fit, ball, volume);
  std::printf("exact ball fit: volume error %.2e, det ratio cv %.2e, min scaled %.3f\n", q.volume_error_rel, q.det_ratio_cv,
              q.nodes.min_scaled);
  EXPECT_LT(std::abs(q.volume_error_rel), 1e-5);
  EXPECT_LT(q.det_ratio_cv, 1e-3);
  EXPECT_EQ(q.gauss.nonpositive, 0);
  EXPECT_EQ(q.gauss.points, 7L * 4 * 4 * 4 * 125);  // 3p/2 + 1 = 5 points per element direction
  EXPECT_EQ(q.nodes.points, 7L * 33 * 33 * 33);    // 3p - 1 = 8 intervals per element + 1 per direction
  EXPECT_GT(q.nodes.min_scaled, 0.5);
  EXPECT_LE(q.nodes.mean_scaled, 1);
  EXPECT_TRUE(q.certificate.positive());
  EXPECT_EQ(q.certificate.elements, 7L * 4 * 4 * 4);
  EXPECT_GT(q.certificate.lower_bound, 0);
  EXPECT_LE(q.certificate.lower_bound, std::min(q.gauss.min_det, q.nodes.min_det));
  // Mirroring the inner cube inverts it: all its points count as non-positive, and the spline
  // solid's signed volume loses twice the cube's.
  fit.patches[0].control.col(0) *= -1;
  const SplineQuality folded = spline_quality(fit, ball, volume);
  EXPECT_EQ(folded.gauss.nonpositive, 4 * 4 * 4 * 125);
  EXPECT_EQ(folded.nodes.nonpositive, 33 * 33 * 33);
  EXPECT_NEAR(folded.nodes.min_scaled, -1, 1e-12);  // the cube's Jacobian is a scaled reflection
  EXPECT_EQ(folded.certificate.negative, 4 * 4 * 4);
  EXPECT_EQ(folded.certificate.certified, 6 * 4 * 4 * 4);
  EXPECT_NEAR(folded.gauss.volume, volume - 2, 1e-5);  // the inner cube [-1/2, 1/2]³ has volume 1
  EXPECT_GT(folded.det_ratio_cv, 0.5);
}

TEST(SplineFit, SinglePatchLayout) {
  const TetMesh ball = ballmap::testing::radial_ball(12);
  FitOptions o;
  o.layout = BallLayout::single;
  o.elements = 6;
  FitStats stats;
  const Multipatch fit = fit_inverse_map(ball, ball.V, o, &stats);
  ASSERT_EQ(fit.patches.size(), 1u);
  EXPECT_EQ(fit.boundary.size(), 6u);
  EXPECT_EQ(stats.samples, 24L * 24 * 24);
  EXPECT_EQ(stats.control_points, 9 * 9 * 9);
  EXPECT_LT(max_error(fit, [](int, const Eigen::Vector3d& x) { return single_patch_ball_map(x); }), 0.05);
}

TEST(SplineFit, RejectsBadInput) {
  const TetMesh ball = ballmap::testing::radial_ball(4);
  FitOptions o;
  o.samples = 3;  // < degree + 1
  EXPECT_THROW(fit_inverse_map(ball, ball.V, o), std::invalid_argument);
  o.samples = 0;
  o.smoothing = -1;
  EXPECT_THROW(fit_inverse_map(ball, ball.V, o), std::invalid_argument);
  EXPECT_THROW(fit_inverse_map(ball, ball.V.topRows(3), {}), std::invalid_argument);
}
