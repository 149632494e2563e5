// SPDX-License-Identifier: GPL-3.0-or-later
// fit_spline, the whole fit as one call: an affine image of the ball is fitted valid and close,
// given knot lines are kept, refinement refines and logs it, and bad options are refused.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "ballmap/fit/cubed_sphere.h"
#include "ballmap/fit/fit_spline.h"
#include "ballmap/fit/multipatch_dofs.h"
#include "test_ball_mesh.h"

using namespace ballmap;

namespace {

// An ellipsoid: the ball mesh's vertices under x -> A x + b, so the inverse map is affine.
RowMatrixX3d ellipsoid(const TetMesh& ball) {
  Eigen::Matrix3d A;
  A << 2, 0.5, 0, 0, 1, -0.3, 0.2, 0, 0.7;
  const Eigen::Vector3d b(5, -1, 2);
  return (ball.V * A.transpose()).rowwise() + b.transpose();
}

SplineFitOptions small_fit() {
  SplineFitOptions o;
  o.fit.elements = 4;
  return o;
}

}  // namespace

TEST(FitSpline, AffineImageOfTheBallIsValidAndClose) {
  const TetMesh ball = ballmap::testing::radial_ball(8);
  const RowMatrixX3d source = ellipsoid(ball);
  std::vector<std::string> lines;
  const SplineFitResult r = fit_spline(ball, source, small_fit(), [&](const std::string& s) { lines.push_back(s); });
  EXPECT_TRUE(r.valid);
  EXPECT_EQ(r.quality.gauss.nonpositive + r.quality.nodes.nonpositive, 0);
  EXPECT_TRUE(r.quality.certificate.positive());
  EXPECT_EQ(r.spline.patches.size(), 7u);
  // An affine map is in the spline space: what is left is the sphere-polyhedron gap of the mesh.
  EXPECT_LT(r.boundary.rms_rel, 0.005);
  EXPECT_LT(std::abs(r.quality.volume_error_rel), 0.02);
  EXPECT_FALSE(r.untangle.has_value());
  EXPECT_EQ(r.smoothing_tried, std::vector<double>{small_fit().fit.smoothing});
  EXPECT_EQ(r.smoothing, small_fit().fit.smoothing);
  // No boundary element is far from the surface: the knot lines stay uniform.
  EXPECT_TRUE(r.refinement_max_errors.empty());
  EXPECT_EQ(r.knots.axes, CubedSphereKnots::uniform(4).axes);
  EXPECT_EQ(number_dofs(r.layout).count, number_dofs(r.spline).count);
  EXPECT_GT(r.seconds, 0);
  for (const std::string& line : lines) EXPECT_EQ(line.find('\n'), std::string::npos);
}

TEST(FitSpline, GivenKnotLinesAreUsedAsTheyAre) {
  const TetMesh ball = ballmap::testing::radial_ball(8);
  SplineFitOptions o = small_fit();
  CubedSphereKnots knots = CubedSphereKnots::uniform(4);
  knots.axes[0] = {0, 0.125, 0.25, 0.5, 0.75, 1};
  knots.radial = {0, 0.5, 0.75, 1};
  o.knot_lines = knots;
  o.refinement.above = 1e-9;  // would refine, were the lines not given
  const SplineFitResult r = fit_spline(ball, ellipsoid(ball), o);
  EXPECT_TRUE(r.valid);
  EXPECT_TRUE(r.refinement_max_errors.empty());
  EXPECT_EQ(r.knots.axes, knots.axes);
  EXPECT_EQ(r.knots.radial, knots.radial);
  EXPECT_EQ(number_dofs(r.spline).count, number_dofs(cubed_sphere_ball(3, knots)).count);
}

TEST(FitSpline, ErrorDrivenKnotLinesRefineWhereTheBoundaryIsFar) {
  const TetMesh ball = ballmap::testing::radial_ball(8);
  SplineFitOptions o = small_fit();
  o.refinement.above = 1e-4;  // below the mesh's sphere-polyhedron gap: every round refines
  o.refinement.rounds = 1;
  o.surface_above = 0;
  std::vector<std::string> lines;
  const SplineFitResult r = fit_spline(ball, ellipsoid(ball), o, [&](const std::string& s) { lines.push_back(s); });
  ASSERT_EQ(r.refinement_max_errors.size(), 1u);
  EXPECT_GT(r.refinement_max_errors[0], 1e-4);
  EXPECT_GT(r.knots.intervals(), 4);
  EXPECT_GT(number_dofs(r.spline).count, number_dofs(cubed_sphere_ball(3, 4)).count);
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines[0].rfind("refinement 1:", 0), 0u) << lines[0];
  EXPECT_TRUE(r.valid);
}

TEST(FitSpline, RejectsKnotLinesOnOnePatchAndNoAttempts) {
  const TetMesh ball = ballmap::testing::radial_ball(4);
  SplineFitOptions o = small_fit();
  o.fit.layout = BallLayout::single;
  o.knot_lines = CubedSphereKnots::uniform(4);
  EXPECT_THROW(fit_spline(ball, ball.V, o), std::invalid_argument);
  SplineFitOptions none = small_fit();
  none.attempts = 0;
  EXPECT_THROW(fit_spline(ball, ball.V, none), std::invalid_argument);
}
