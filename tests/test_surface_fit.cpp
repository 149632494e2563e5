// SPDX-License-Identifier: GPL-3.0-or-later
// fit_boundary_to_surface: a bump on the boundary of the exact seven-patch ball pulled back onto a
// triangulated sphere with det J > 0 kept and the far side untouched, in any units, and further by
// regional passes where the whole pass stops; a spline on
// the surface and a folded one left alone; the gradient of the pass's energy (barrier plus surface term, the
// boundary control points free) against finite differences.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <vector>

#include "ballmap/fit/boundary_error.h"
#include "ballmap/fit/cubed_sphere.h"
#include "ballmap/fit/jacobian_certificate.h"
#include "ballmap/fit/jacobian_stats.h"
#include "ballmap/fit/spline_quality.h"
#include "ballmap/fit/surface_fit.h"
#include "test_sphere_surface.h"
#include "../fit/src/spline_energy.h"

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

// The input surface of the bump tests, a triangulated unit sphere, and the exact 4-element ball.
struct SphereCase {
  RowMatrixX3d V;
  RowMatrixX3i F;
  Multipatch ball = cubed_sphere_ball(3, 4);
  SphereCase() { sphere_surface(64, V, F); }
};

// det J > 0 where spline_quality samples, and between by the certificate.
void expect_valid(const Multipatch& fit) {
  EXPECT_EQ(gauss_jacobian_stats(fit, 5).nonpositive, 0);
  EXPECT_EQ(node_jacobian_stats(fit).nonpositive, 0);
  EXPECT_TRUE(certify_jacobian(fit).positive());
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
  EXPECT_NE(r.kept_state, SurfaceState::none);
  EXPECT_TRUE(r.rejected.empty()) << to_string(r.rejected);
  EXPECT_LT(r.max_after, r.max_before / 5);
  EXPECT_LT(r.rms_after, r.rms_before / 5);
  EXPECT_DOUBLE_EQ(r.max_after, spline_boundary_error(fit, V, F).max_rel);
  EXPECT_GT(r.free_control_points, 0);
  EXPECT_GT(r.solves, 0);
  // Valid, and the returned quality is the new spline's.
  expect_valid(fit);
  EXPECT_EQ(quality.gauss.min_scaled, spline_quality(fit, ball, kBallVolume).gauss.min_scaled);
  // Only control points near the bump move: shell patch 2, on the other side of the ball, keeps
  // every one.
  EXPECT_TRUE(fit.patches[2].control == before.patches[2].control);
  EXPECT_FALSE(fit.patches[1].control == before.patches[1].control);
}

TEST(SurfaceFit, RegionalPassesGoOnWhereTheWholePassStops) {
  // Bumps on two opposite shells and a work limit (point evaluations, not time) that ends the pass
  // over the whole boundary after 2 solves. The regional passes, each with that limit, go on
  // around the worst spots and leave a lower max (measured: 1.3e-4 -> 9.6e-5 of the diagonal,
  // 2 regions; without them the result is the whole pass's).
  const SphereCase s;
  const RowMatrixX3d& V = s.V;
  const RowMatrixX3i& F = s.F;
  const Multipatch& ball = s.ball;
  Multipatch two = bumped_ball(0.15);
  TensorVolume& other = two.patches[2];
  other.control.row(other.index(3, 3, other.count(2) - 1)) *= 1.12;
  constexpr long kLimit = 3'000'000;
  Multipatch whole = two, regional = two;
  SplineQuality q_whole = spline_quality(whole, ball, kBallVolume), q_regional = q_whole;
  ASSERT_EQ(q_whole.gauss.nonpositive + q_whole.nodes.nonpositive, 0);
  const SplineSurfaceFitResult a = fit_boundary_to_surface(whole, ball, V, F, kBallVolume, q_whole, 1e-5, 0, kLimit);
  const SplineSurfaceFitResult b = fit_boundary_to_surface(regional, ball, V, F, kBallVolume, q_regional, 1e-5, 1e-5, kLimit);
  EXPECT_EQ(a.regions, 0);
  EXPECT_TRUE(a.passes.empty());
  EXPECT_GE(b.regions, 1);
  EXPECT_LT(b.max_after, 0.9 * a.max_after);
  EXPECT_DOUBLE_EQ(b.max_after, spline_boundary_error(regional, V, F).max_rel);
  // Every pass tried is recorded: the kept ones with the max in their region fallen and no
  // reason, the others with their reason; the last kept one left the result's max.
  int kept = 0;
  const RegionalPass* last_kept = nullptr;
  for (const RegionalPass& p : b.passes) {
    EXPECT_EQ(p.rejected.empty(), p.kept_state != SurfaceState::none);
    if (p.kept_state == SurfaceState::none) continue;
    ++kept, last_kept = &p;
    EXPECT_LT(p.region_max_after, p.region_max_before);
  }
  EXPECT_EQ(kept, b.regions);
  ASSERT_NE(last_kept, nullptr);
  EXPECT_DOUBLE_EQ(last_kept->max_after, b.max_after);
  expect_valid(regional);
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
  EXPECT_EQ(r.kept_state, SurfaceState::none);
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

// The pass on the bumped ball in other units (every length times s): it pulls the bump back at
// every scale. A solve's first step -∇E goes with 1/s and the room to the barrier with s, so the
// line search must be able to shorten it by 10¹² (with Ceres' 20 trials the solve at s = 10⁻⁶
// ended where it started and the pass kept nothing).
TEST(SurfaceFit, PullsABumpBackInAnyUnits) {
  RowMatrixX3d V0;
  RowMatrixX3i F;
  sphere_surface(64, V0, F);
  const Multipatch ball = cubed_sphere_ball(3, 4);
  for (const double s : {1e-6, 1e6}) {
    Multipatch fit = bumped_ball(0.15);
    for (TensorVolume& T : fit.patches) T.control *= s;
    const double volume = kBallVolume * s * s * s;
    SplineQuality quality = spline_quality(fit, ball, volume);
    const SplineSurfaceFitResult r = fit_boundary_to_surface(fit, ball, s * V0, F, volume, quality, 0.002);
    EXPECT_TRUE(r.improved) << "scale " << s;
    EXPECT_LT(r.max_after, r.max_before / 5) << "scale " << s;
    EXPECT_TRUE(certify_jacobian(fit).positive()) << "scale " << s;
  }
}

// The surface pass's energy on the bumped ball, every dof free (the boundary ones untied, as in the
// pass), with samples on the sphere sides of shells 1 and 2 (their shared edge included, so
// samples of two patches reach the same unknowns) pulled towards 0.9 times their position: its
// gradient matches central differences of its values.
TEST(SurfaceFit, EnergyGradientWithTheSurfaceTermMatchesFiniteDifferences) {
  using namespace detail;
  const Multipatch ball = cubed_sphere_ball(3, 4);
  const Multipatch fit = bumped_ball(0.15);
  UntangleSetup s = untangle_setup(fit, ball, 0, 0);
  choose_unknowns(s, fit, fit, std::vector<char>(s.dofs.count, 1), true);
  std::fill(s.anchor.begin(), s.anchor.end(), std::numeric_limits<double>::quiet_NaN());
  std::vector<std::vector<SurfaceSample>> surface(fit.patches.size());
  std::set<int> touched;  // unknowns a sample depends on
  for (const PatchSide& b : ball.boundary) {
    if (b.patch != 1 && b.patch != 2) continue;
    const TensorVolume& T = fit.patches[b.patch];
    const int d = side_direction(b.side), e = (d + 1) % 3, f = (d + 2) % 3;
    for (const double te : {0.0, 0.3, 0.55})
      for (const double tf : {0.0, 0.4, 0.8}) {
        Eigen::Vector3d uvw;
        uvw(d) = side_at_end(b.side) ? T.bases[d].hi() : T.bases[d].lo();
        uvw(e) = T.bases[e].lo() + te * (T.bases[e].hi() - T.bases[e].lo());
        uvw(f) = T.bases[f].lo() + tf * (T.bases[f].hi() - T.bases[f].lo());
        SurfaceSample sample = surface_sample(T, uvw);
        for (const int a : sample.control) touched.insert(s.points[b.patch].free[a]);
        const Eigen::Vector3d y = T.point(uvw);
        sample.target = 0.9 * y, sample.normal = y.normalized(), sample.weight = 2.0;
        surface[b.patch].push_back(std::move(sample));
      }
  }
  ASSERT_FALSE(touched.count(-1));  // every control point is free
  SplineEnergy energy(fit, s.points, s.unknowns, s.n, s.anchor, s.anchor_weight);
  const double barrier = energy.evaluate(s.x.data(), kBarrierEps, nullptr);
  energy.set_surface(&surface);
  std::vector<double> gradient(energy.num_parameters());
  const double e = energy.evaluate(s.x.data(), kBarrierEps, gradient.data());
  ASSERT_TRUE(std::isfinite(barrier));
  EXPECT_GT(e, barrier * (1 + 1e-6));  // the samples are off their targets
  double scale = 0;
  for (const double g : gradient) scale = std::max(scale, std::abs(g));
  const double h = 1e-6;
  for (const int u : touched)
    for (int c = 0; c < 3; ++c) {
      std::vector<double> x = s.x;
      x[3 * u + c] += h;
      const double plus = energy.evaluate(x.data(), kBarrierEps, nullptr);
      x[3 * u + c] -= 2 * h;
      const double minus = energy.evaluate(x.data(), kBarrierEps, nullptr);
      EXPECT_NEAR(gradient[3 * u + c], (plus - minus) / (2 * h), 1e-6 * scale) << "unknown " << u << " coordinate " << c;
    }
}

}  // namespace
}  // namespace ballmap
