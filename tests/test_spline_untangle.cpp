// SPDX-License-Identifier: GPL-3.0-or-later
// untangle_spline: the analytic gradient of its energy against finite differences, a folded
// seven-patch ball made valid with its boundary and interfaces kept, a fold that only the det J
// nodes see repaired on both grids, a deep fold repaired locally, a fold of the boundary
// surface repaired by moving boundary control points near it, the same stopped at a work limit
// the same way every time, a valid one left untouched;
// improve_spline raising a nearly collapsed spot and leaving folded and good splines alone; the
// scaled-Jacobian floor term's value and gradient.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/LU>

#include "ballmap/fit/cubed_sphere.h"
#include "ballmap/fit/jacobian_certificate.h"
#include "ballmap/fit/jacobian_stats.h"
#include "ballmap/fit/multipatch_dofs.h"
#include "ballmap/fit/spline_quality.h"
#include "ballmap/fit/spline_untangle.h"
#include "test_pushed_ball.h"
#include "../fit/src/spline_energy.h"

namespace ballmap {
namespace {

// The exact seven-patch ball (degree 3, 3 elements per direction) with interior control point
// (2, 2, 2) of the inner cube pushed far enough to fold it.
Multipatch folded_ball() {
  Multipatch mp = cubed_sphere_ball(3, 3);
  TensorVolume& cube = mp.patches[0];
  cube.control.row(cube.index(2, 2, 2)) += Eigen::RowVector3d(1.5, 0.5, 0.4);
  return mp;
}

// The exact ball with the control point of shell patch 1 next to the sphere (w = count - 2) pushed
// 1.6 times their distance beyond its boundary neighbour: det J < 0 on the sphere between the Gauss
// points, at det J nodes only.
Multipatch folded_at_sphere() {
  Multipatch mp = cubed_sphere_ball(3, 3);
  TensorVolume& shell = mp.patches[1];
  const int n = shell.count(2);
  const int inner = shell.index(2, 2, n - 2), outer = shell.index(2, 2, n - 1);
  shell.control.row(inner) += 2.6 * (shell.control.row(outer) - shell.control.row(inner));
  return mp;
}

// Expects every boundary control point of fit as in before.
void expect_boundary_kept(const Multipatch& fit, const Multipatch& before) {
  const MultipatchDofs dofs = number_dofs(before);
  for (size_t p = 0; p < fit.patches.size(); ++p)
    for (int a = 0; a < fit.patches[p].control.rows(); ++a)
      if (dofs.on_boundary[dofs.global[p][a]]) {
        EXPECT_TRUE(fit.patches[p].control.row(a) == before.patches[p].control.row(a)) << "patch " << p << " point " << a;
      }
}

// ball (an exact cubed-sphere ball, 8 elements) with boundary control point (5, 5) of shell patch 1
// pushed 3 times its distance to its neighbour along u: x_u reverses on the sphere. push: its length.
Multipatch folded_boundary_surface(const Multipatch& ball, double* push = nullptr) {
  Multipatch mp = ball;
  TensorVolume& shell = mp.patches[1];
  const int n = shell.count(2);
  const Eigen::RowVector3d d = 3.0 * (shell.control.row(shell.index(6, 5, n - 1)) - shell.control.row(shell.index(5, 5, n - 1)));
  shell.control.row(shell.index(5, 5, n - 1)) += d;
  if (push) *push = d.norm();
  return mp;
}

void expect_same_controls(const Multipatch& a, const Multipatch& b) {
  ASSERT_EQ(a.patches.size(), b.patches.size());
  for (size_t p = 0; p < a.patches.size(); ++p) EXPECT_TRUE(a.patches[p].control == b.patches[p].control) << "patch " << p;
}

// node_intervals: 0, the Gauss points only; else also every jacobian_nodes point of that many
// intervals per element.
void expect_gradient_matches_finite_differences(int node_intervals) {
  const Multipatch ball = cubed_sphere_ball(3, 3);
  Multipatch fit = folded_ball();
  const double eps = 0.3;  // regularized: finite also where det J < 0
  Eigen::VectorXd gradient;
  spline_untangle_energy(fit, ball, eps, node_intervals, &gradient);
  const MultipatchDofs dofs = number_dofs(fit);
  std::vector<int> unknown_dof;  // unknown -> global dof
  for (int g = 0; g < dofs.count; ++g)
    if (!dofs.on_boundary[g]) unknown_dof.push_back(g);
  ASSERT_EQ(gradient.size(), 3 * static_cast<long>(unknown_dof.size()));
  // Moves every copy of global dof g by t along coordinate d.
  const auto shifted = [&](int g, int d, double t) {
    Multipatch m = fit;
    for (size_t p = 0; p < m.patches.size(); ++p)
      for (int a = 0; a < m.patches[p].control.rows(); ++a)
        if (dofs.global[p][a] == g) m.patches[p].control(a, d) += t;
    return m;
  };
  const int pushed = dofs.global[0][fit.patches[0].index(2, 2, 2)];
  std::vector<int> checked = {pushed, dofs.global[0][fit.patches[0].index(5, 2, 3)]};  // the folded point, an interface point
  for (size_t u = 0; u < unknown_dof.size(); u += 97) checked.push_back(unknown_dof[u]);
  const double h = 1e-6;
  const double scale = gradient.cwiseAbs().maxCoeff();
  for (int g : checked) {
    const int u = static_cast<int>(std::lower_bound(unknown_dof.begin(), unknown_dof.end(), g) - unknown_dof.begin());
    ASSERT_EQ(unknown_dof[u], g);
    for (int d = 0; d < 3; ++d) {
      const double fd = (spline_untangle_energy(shifted(g, d, h), ball, eps, node_intervals, nullptr) -
                         spline_untangle_energy(shifted(g, d, -h), ball, eps, node_intervals, nullptr)) /
                        (2 * h);
      EXPECT_NEAR(gradient(3 * u + d), fd, 1e-6 * scale) << "dof " << g << " coordinate " << d;
    }
  }
}

TEST(SplineUntangle, GradientMatchesFiniteDifferences) { expect_gradient_matches_finite_differences(0); }

TEST(SplineUntangle, GradientWithNodesMatchesFiniteDifferences) {
  const Multipatch ball = cubed_sphere_ball(3, 3);
  // The energy grows by the nodes' terms.
  EXPECT_GT(spline_untangle_energy(folded_ball(), ball, 0.3, 2, nullptr),
            spline_untangle_energy(folded_ball(), ball, 0.3, 0, nullptr));
  expect_gradient_matches_finite_differences(2);
}

TEST(SplineUntangle, UnfoldsAndKeepsBoundaryAndInterfaces) {
  const Multipatch ball = cubed_sphere_ball(3, 3);
  Multipatch fit = folded_ball();
  const Multipatch before = fit;
  ASSERT_GT(gauss_jacobian_stats(fit, 4).nonpositive, 0);
  const SplineUntangleResult r = untangle_spline(fit, ball);
  EXPECT_GT(r.nonpositive_before, 0);
  EXPECT_LT(r.min_det_before, 0);
  EXPECT_TRUE(r.success);
  EXPECT_EQ(r.nonpositive_after, 0);
  EXPECT_GT(r.min_det_after, 0);
  EXPECT_GT(r.lbfgs_iterations, 0);
  EXPECT_EQ(gauss_jacobian_stats(fit, 5).nonpositive, 0);
  EXPECT_EQ(node_jacobian_stats(fit).nonpositive, 0);
  EXPECT_TRUE(certify_jacobian(fit).positive());  // between the nodes too
  expect_boundary_kept(fit, before);
  EXPECT_EQ(build_multipatch(fit.patches, 0).interfaces.size(), 18u);
}

// A fold that spline_quality's defaults (degree 3, 3 elements: 5³ Gauss points per element, 25³
// det J nodes per patch) find at the nodes only: det J > 0 at every Gauss point, so an
// untangling over the Gauss points alone leaves it.
TEST(SplineUntangle, UnfoldsWhatOnlyTheNodesSee) {
  const Multipatch ball = cubed_sphere_ball(3, 3);
  Multipatch fit = folded_at_sphere();
  const Multipatch before = fit;
  ASSERT_EQ(gauss_jacobian_stats(fit, 4).nonpositive, 0);
  ASSERT_EQ(gauss_jacobian_stats(fit, 5).nonpositive, 0);
  ASSERT_GT(node_jacobian_stats(fit).nonpositive, 0);
  const SplineUntangleResult r = untangle_spline(fit, ball);
  EXPECT_EQ(r.nonpositive_before, 0);
  EXPECT_EQ(r.node_points, 7L * 25 * 25 * 25);
  EXPECT_EQ(r.node_nonpositive_before, node_jacobian_stats(before).nonpositive);
  EXPECT_LT(r.min_node_det_before, 0);
  EXPECT_TRUE(r.success);
  EXPECT_GT(r.active_points, 0);
  EXPECT_EQ(r.nonpositive_after, 0);
  EXPECT_EQ(r.node_nonpositive_after, 0);
  EXPECT_GT(r.min_node_det_after, 0);
  EXPECT_EQ(gauss_jacobian_stats(fit, 5).nonpositive, 0);
  EXPECT_EQ(node_jacobian_stats(fit).nonpositive, 0);
  EXPECT_TRUE(certify_jacobian(fit).positive());  // between the nodes too
  expect_boundary_kept(fit, before);
}

// A fold deep in the inner cube of a finer ball (8 elements): the first round frees only the
// control points near it, so the six shells keep every control point bit for bit.
TEST(SplineUntangle, UnfoldsLocallyAndKeepsTheRestOfTheNet) {
  const Multipatch ball = cubed_sphere_ball(3, 8);
  Multipatch fit = ball;
  TensorVolume& cube = fit.patches[0];
  cube.control.row(cube.index(5, 5, 5)) += Eigen::RowVector3d(0.6, 0.2, 0.1);
  const Multipatch before = fit;
  ASSERT_GT(gauss_jacobian_stats(fit, 5).nonpositive, 0);
  const SplineUntangleResult r = untangle_spline(fit, ball);
  EXPECT_TRUE(r.success);
  EXPECT_EQ(r.rounds, 1);
  EXPECT_EQ(gauss_jacobian_stats(fit, 5).nonpositive, 0);
  EXPECT_EQ(node_jacobian_stats(fit).nonpositive, 0);
  EXPECT_TRUE(certify_jacobian(fit).positive());  // between the nodes too
  const MultipatchDofs dofs = number_dofs(ball);
  long interior = 0;
  for (int g = 0; g < dofs.count; ++g) interior += !dofs.on_boundary[g];
  EXPECT_LT(r.free_control_points, interior / 4);
  for (size_t p = 1; p < fit.patches.size(); ++p) EXPECT_TRUE(fit.patches[p].control == before.patches[p].control) << "patch " << p;
  EXPECT_FALSE(fit.patches[0].control == before.patches[0].control);
}

// A fold of the boundary surface itself: boundary control point (5, 5) of shell patch 1 (8
// elements) pushed 3 times its distance to its neighbour along u, so x_u reverses on the sphere and no
// interior control point can lift det J there. The boundary rounds move boundary control points
// near it only: every other patch keeps its boundary, and no point moves as far as the push.
TEST(SplineUntangle, UnfoldsTheBoundarySurfaceLocally) {
  const Multipatch ball = cubed_sphere_ball(3, 8);
  double push = 0;
  Multipatch fit = folded_boundary_surface(ball, &push);
  const Multipatch before = fit;
  ASSERT_GT(node_jacobian_stats(fit).nonpositive, 0);
  const SplineUntangleResult r = untangle_spline(fit, ball);
  EXPECT_TRUE(r.success);
  EXPECT_GE(r.rounds, 2);  // the interior round alone cannot
  EXPECT_GT(r.boundary_moved, 0);
  EXPECT_GT(r.boundary_max_move, 0);
  EXPECT_LT(r.boundary_max_move, push);
  EXPECT_EQ(gauss_jacobian_stats(fit, 5).nonpositive, 0);
  EXPECT_EQ(node_jacobian_stats(fit).nonpositive, 0);
  EXPECT_TRUE(certify_jacobian(fit).positive());  // between the nodes too
  const MultipatchDofs dofs = number_dofs(ball);
  for (size_t p = 0; p < fit.patches.size(); ++p) {
    if (p == 1) continue;
    for (int a = 0; a < fit.patches[p].control.rows(); ++a)
      if (dofs.on_boundary[dofs.global[p][a]]) {
        EXPECT_TRUE(fit.patches[p].control.row(a) == before.patches[p].control.row(a)) << "patch " << p << " point " << a;
      }
  }
}

// Work, not time, bounds the untangling: two runs with the same limit (a quarter of the work the
// boundary fold above takes without one) give the same control points bit for bit, and a limit
// that the first measurement of the check grids uses up leaves the fold as it is.
TEST(SplineUntangle, StopsAtItsWorkLimitTheSameWayEveryTime) {
  const Multipatch ball = cubed_sphere_ball(3, 8);
  const Multipatch fit = folded_boundary_surface(ball);
  Multipatch full = fit;
  const SplineUntangleResult all = untangle_spline(full, ball);
  ASSERT_TRUE(all.success);
  Multipatch a = fit, b = fit;
  const SplineUntangleResult ra = untangle_spline(a, ball, 0, 0, all.work / 4);
  const SplineUntangleResult rb = untangle_spline(b, ball, 0, 0, all.work / 4);
  EXPECT_EQ(ra.work, rb.work);
  EXPECT_EQ(ra.outer_iterations, rb.outer_iterations);
  expect_same_controls(a, b);
  Multipatch c = fit;
  const SplineUntangleResult rc = untangle_spline(c, ball, 0, 0, 1);
  EXPECT_FALSE(rc.success);
  EXPECT_EQ(rc.outer_iterations, 0);
  EXPECT_GT(rc.work, 0);
  expect_same_controls(c, fit);
}

TEST(SplineUntangle, LeavesAValidSplineUntouched) {
  const Multipatch ball = cubed_sphere_ball(3, 3);
  Multipatch fit = ball;
  const SplineUntangleResult r = untangle_spline(fit, ball);
  EXPECT_TRUE(r.success);
  EXPECT_EQ(r.nonpositive_before, 0);
  EXPECT_EQ(r.nonpositive_after, 0);
  EXPECT_EQ(r.node_nonpositive_before, 0);
  EXPECT_EQ(r.lbfgs_iterations, 0);
  EXPECT_NEAR(r.min_det_before, 1, 0.5);  // D is relative: about 1 on the exact ball
  expect_same_controls(fit, ball);
}

// improve_spline: an inner-cube control point of the 8-element ball pushed 3.3 spacings along u,
// so the elements there nearly collapse (still valid, smallest D 0.026; the exact ball's is 0.7).
// The interior control points near them restore the volume; the shells keep every control point.
TEST(SplineImprove, RaisesTheSmallestVolumeRatioLocally) {
  const Multipatch ball = cubed_sphere_ball(3, 8);
  Multipatch fit = pushed_ball(8, 5, 3.3);
  const Multipatch before = fit;
  SplineQuality quality = spline_quality(fit, ball, 1);
  const SplineImproveResult r = improve_spline(fit, ball, 1, quality);
  ASSERT_GT(r.min_det_before, 0);
  ASSERT_LT(r.min_det_before, 0.05);
  EXPECT_TRUE(r.improved);
  EXPECT_GT(r.min_det_after, 0.5);
  EXPECT_GE(r.min_scaled_after, r.min_scaled_before);
  EXPECT_EQ(gauss_jacobian_stats(fit, 5).nonpositive, 0);
  EXPECT_EQ(node_jacobian_stats(fit).nonpositive, 0);
  EXPECT_TRUE(certify_jacobian(fit).positive());  // between the nodes too
  EXPECT_EQ(quality.gauss.min_scaled, spline_quality(fit, ball, 1).gauss.min_scaled);  // the returned state's
  for (size_t p = 1; p < fit.patches.size(); ++p) EXPECT_TRUE(fit.patches[p].control == before.patches[p].control) << "patch " << p;
  EXPECT_FALSE(fit.patches[0].control == before.patches[0].control);
}

// improve_spline on a skewed fit whose volume is fine: a shell control point under the sphere pushed
// along the sphere by 1.5 spacings shears the elements there (smallest scaled Jacobian well below
// the exact ball's 0.6, smallest D above 0.05). With the scaled Jacobian's trigger just above that
// minimum the control points near it, the boundary ones tied, raise it; with neither trigger the
// fit stays.
TEST(SplineImprove, RaisesTheSmallestScaledJacobianOfASkewedFit) {
  const Multipatch ball = cubed_sphere_ball(3, 8);
  Multipatch fit = ball;
  TensorVolume& shell = fit.patches[1];
  const int i = 5, j = 5, k = shell.count(2) - 2;
  const Eigen::RowVector3d step = shell.control.row(shell.index(i + 1, j, k)) - shell.control.row(shell.index(i, j, k));
  shell.control.row(shell.index(i, j, k)) += 1.5 * step;
  SplineQuality quality = spline_quality(fit, ball, 1);
  const double skewed = std::min(quality.gauss.min_scaled, quality.nodes.min_scaled);
  ASSERT_LT(skewed, 0.4);
  ASSERT_EQ(quality.gauss.nonpositive + quality.nodes.nonpositive, 0);
  Multipatch untouched = fit;
  SplineQuality untouched_quality = quality;
  const SplineImproveResult none = improve_spline(untouched, ball, 1, untouched_quality, 0, 0);
  EXPECT_FALSE(none.improved);
  EXPECT_EQ(none.free_control_points, 0);
  expect_same_controls(untouched, fit);
  const SplineImproveResult r = improve_spline(fit, ball, 1, quality, 0, skewed + 0.01);
  std::printf("min scaled J %.4f -> %.4f, smallest D %.4f -> %.4f, %d free, %d boundary moved (max %.2e), %d solves\n",
              r.min_scaled_before, r.min_scaled_after, r.min_det_before, r.min_det_after, r.free_control_points,
              r.boundary_moved, r.boundary_max_move, r.solves);
  EXPECT_TRUE(r.improved);
  EXPECT_NEAR(r.min_scaled_before, skewed, 1e-15);
  EXPECT_GT(r.min_scaled_after, skewed + 0.1);
  EXPECT_TRUE(certify_jacobian(fit).positive());
  EXPECT_NEAR(std::min(quality.gauss.min_scaled, quality.nodes.min_scaled), r.min_scaled_after, 1e-15);
  EXPECT_LT(r.boundary_max_move, 0.05);  // the unit ball: a tenth of an element at most, about
  for (int p : {0, 2, 3}) EXPECT_TRUE(fit.patches[p].control == ball.patches[p].control) << "patch " << p;
}

// The floor on the scaled Jacobian: 0 at and above the floor and for orthogonal columns of any
// lengths, w (floor/s - 1)² below it, growing without bound as the columns become coplanar, and its
// gradient equal to central differences.
TEST(ScaledFloorTerm, ValueAndGradient) {
  using detail::scaled_floor_term;
  const Eigen::Matrix3d box = Eigen::Vector3d(0.1, 2.0, 7.0).asDiagonal();
  Eigen::Matrix3d dJ = Eigen::Matrix3d::Zero();
  EXPECT_EQ(scaled_floor_term(box, 0.05, 3.0, &dJ), 0.0);
  EXPECT_EQ(dJ.norm(), 0.0);
  // Shear: the third column leans over the first two, s = 1 / sqrt(1 + a²).
  const auto sheared = [](double a) {
    Eigen::Matrix3d J = Eigen::Matrix3d::Identity();
    J.col(2) << a, 0, 1;
    return J;
  };
  const double a = 40;  // s ≈ 0.025
  const double s = 1 / std::sqrt(1 + a * a);
  EXPECT_NEAR(scaled_floor_term(sheared(a), 0.05, 3.0, nullptr), 3.0 * std::pow(0.05 / s - 1, 2), 1e-12);
  EXPECT_GT(scaled_floor_term(sheared(1e5), 0.05, 3.0, nullptr), 1e7);
  // A rotated, column-scaled shear (scaled Jacobian 1/sqrt(901)) for the gradient.
  Eigen::Matrix3d Rz, Rx;
  Rz << std::cos(0.7), -std::sin(0.7), 0, std::sin(0.7), std::cos(0.7), 0, 0, 0, 1;
  Rx << 1, 0, 0, 0, std::cos(-1.1), -std::sin(-1.1), 0, std::sin(-1.1), std::cos(-1.1);
  Eigen::Matrix3d J = Rz * Rx * sheared(30) * Eigen::Vector3d(1.0, 2.0, 0.5).asDiagonal();
  ASSERT_GT(J.determinant(), 0);
  ASSERT_LT(J.determinant() / J.colwise().norm().prod(), 0.05);
  ASSERT_GT(J.determinant() / J.colwise().norm().prod(), 0.01);
  Eigen::Matrix3d G = Eigen::Matrix3d::Zero();
  scaled_floor_term(J, 0.05, 2.0, &G);
  const double h = 1e-7;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      Eigen::Matrix3d Jp = J, Jm = J;
      Jp(r, c) += h, Jm(r, c) -= h;
      const double fd = (scaled_floor_term(Jp, 0.05, 2.0, nullptr) - scaled_floor_term(Jm, 0.05, 2.0, nullptr)) / (2 * h);
      EXPECT_NEAR(G(r, c), fd, 1e-5 * std::max(1.0, std::abs(fd))) << r << " " << c;
    }
  // Folded: the barrier's, not the floor's.
  J.col(2) *= -1;
  EXPECT_EQ(scaled_floor_term(J, 0.05, 2.0, nullptr), 0.0);
}

// A fit with a fold is untangle_spline's, one far from collapse needs nothing: both untouched.
TEST(SplineImprove, LeavesFoldedAndGoodSplinesUntouched) {
  const Multipatch ball = cubed_sphere_ball(3, 3);
  Multipatch folded = folded_ball();
  const Multipatch folded_before = folded;
  SplineQuality folded_quality = spline_quality(folded, ball, 1);
  EXPECT_FALSE(improve_spline(folded, ball, 1, folded_quality).improved);
  expect_same_controls(folded, folded_before);
  Multipatch good = ball;
  SplineQuality good_quality = spline_quality(good, ball, 1);
  const SplineImproveResult r = improve_spline(good, ball, 1, good_quality);
  EXPECT_FALSE(r.improved);
  EXPECT_EQ(r.free_control_points, 0);
  expect_same_controls(good, ball);
}

}  // namespace
}  // namespace ballmap
