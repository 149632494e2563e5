// SPDX-License-Identifier: GPL-3.0-or-later
// fit_boundary_to_surface: a bump on the boundary of the exact seven-patch ball pulled back onto a
// triangulated sphere with det J > 0 kept and the far side untouched; a spline on the surface
// and a folded one left alone.
#include <gtest/gtest.h>

#include <cmath>

#include "ballmap/fit/boundary_error.h"
#include "ballmap/fit/cubed_sphere.h"
#include "ballmap/fit/jacobian_certificate.h"
#include "ballmap/fit/jacobian_stats.h"
#include "ballmap/fit/spline_quality.h"
#include "ballmap/fit/surface_fit.h"
#include "test_sphere_surface.h"

namespace ballmap {
namespace {

constexpr double kBallVolume = 4 * M_PI / 3;

// The exact ball (degree 3, 4 elements) with boundary control point (3, 3) of shell patch 1 moved
// out by `bump` along its position: a bump on the sphere, still a valid spline.
Multipatch bumped_ball(double bump) {
  Multipatch mp = cubed_sphere_ball(3, 4);
  TensorVolume& shell = mp.patches[1];
  const int a = shell.index(3, 3, shell.count(2) - 1);
  shell.control.row(a) *= 1 + bump;
  return mp;
}

void expect_same_controls(const Multipatch& a, const Multipatch& b) {
  for (size_t p = 0; p < a.patches.size(); ++p) EXPECT_TRUE(a.patches[p].control == b.patches[p].control) << "patch " << p;
}

TEST(SurfaceFit, PullsABumpBackOntoTheSurface) {
  RowMatrixX3d V;
  RowMatrixX3i F;
  sphere_surface(64, V, F);
  const Multipatch ball = cubed_sphere_ball(3, 4);
  Multipatch fit = bumped_ball(0.15);
  const Multipatch before = fit;
  SplineQuality quality = spline_quality(fit, ball, kBallVolume);
  ASSERT_EQ(quality.gauss.nonpositive + quality.nodes.nonpositive, 0);
  const SplineSurfaceFitResult r = fit_boundary_to_surface(fit, ball, V, F, kBallVolume, quality, 0.002);
  ASSERT_GT(r.max_before, 0.015);  // of the diagonal 2 (measured: 0.020)
  EXPECT_TRUE(r.improved);
  EXPECT_LT(r.max_after, r.max_before / 5);
  EXPECT_LT(r.rms_after, r.rms_before / 5);
  EXPECT_DOUBLE_EQ(r.max_after, spline_boundary_error(fit, V, F).max_rel);
  EXPECT_GT(r.free_control_points, 0);
  EXPECT_GT(r.solves, 0);
  // Valid where spline_quality samples, and the returned quality is the new spline's.
  EXPECT_EQ(gauss_jacobian_stats(fit, 5).nonpositive, 0);
  EXPECT_EQ(node_jacobian_stats(fit).nonpositive, 0);
  EXPECT_TRUE(certify_jacobian(fit).positive());  // between the nodes too
  EXPECT_EQ(quality.gauss.min_scaled, spline_quality(fit, ball, kBallVolume).gauss.min_scaled);
  // Only control points near the bump move: shell patch 2, on the other side of the ball, keeps
  // every one.
  EXPECT_TRUE(fit.patches[2].control == before.patches[2].control);
  EXPECT_FALSE(fit.patches[1].control == before.patches[1].control);
}

TEST(SurfaceFit, LeavesASplineOnTheSurfaceAndAFoldedOneUntouched) {
  RowMatrixX3d V;
  RowMatrixX3i F;
  sphere_surface(64, V, F);
  const Multipatch ball = cubed_sphere_ball(3, 4);
  Multipatch exact = ball;
  SplineQuality exact_quality = spline_quality(exact, ball, kBallVolume);
  const SplineSurfaceFitResult r = fit_boundary_to_surface(exact, ball, V, F, kBallVolume, exact_quality, 0.002);
  EXPECT_LT(r.max_before, 0.002);
  EXPECT_FALSE(r.improved);
  EXPECT_EQ(r.free_control_points, 0);
  expect_same_controls(exact, ball);

  Multipatch folded = bumped_ball(0.15);
  TensorVolume& cube = folded.patches[0];
  cube.control.row(cube.index(3, 3, 3)) += Eigen::RowVector3d(1.5, 0.5, 0.4);
  const Multipatch folded_before = folded;
  SplineQuality folded_quality = spline_quality(folded, ball, kBallVolume);
  ASSERT_GT(folded_quality.gauss.nonpositive + folded_quality.nodes.nonpositive, 0);
  EXPECT_FALSE(fit_boundary_to_surface(folded, ball, V, F, kBallVolume, folded_quality, 0.002).improved);
  expect_same_controls(folded, folded_before);
}

}  // namespace
}  // namespace ballmap
