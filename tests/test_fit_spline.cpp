// SPDX-License-Identifier: GPL-3.0-or-later
// fit_spline, the whole fit as one call: an affine image of the ball is fitted valid and close, a
// boundary beyond the limit is judged, given knot lines are kept, refinement refines, logs it and
// drops a round that does not pay, local smoothing takes the folds of a noisy map, bad options are
// refused.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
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
  EXPECT_TRUE(r.boundary_within);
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

TEST(FitSpline, ABoundaryFartherThanTheLimitIsJudgedButTheSplineKept) {
  const TetMesh ball = ballmap::testing::radial_ball(8);
  const RowMatrixX3d source = ellipsoid(ball);
  SplineFitOptions o = small_fit();
  const SplineFitResult r = fit_spline(ball, source, o);
  ASSERT_GT(r.boundary.max_rel, 0);  // the sphere-polyhedron gap
  o.max_boundary_error = 0.5 * r.boundary.max_rel;
  const SplineFitResult tight = fit_spline(ball, source, o);
  EXPECT_TRUE(tight.valid);
  EXPECT_FALSE(tight.boundary_within);
  EXPECT_EQ(tight.boundary.max_rel, r.boundary.max_rel);  // the verdict, not another fit
  o.max_boundary_error = 0;
  EXPECT_TRUE(fit_spline(ball, source, o).boundary_within);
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
  o.refinement.min_gain = 0;  // kept whatever it gains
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

TEST(FitSpline, ARefinementThatDoesNotLowerTheErrorIsDropped) {
  // The affine map is in the spline space: what is left at the boundary is the gap between the
  // mesh's polyhedron and the sphere, which finer knot lines do not close.
  const TetMesh ball = ballmap::testing::radial_ball(8);
  SplineFitOptions o = small_fit();
  o.refinement.above = 1e-4;
  o.surface_above = 0;
  std::vector<std::string> lines;
  const SplineFitResult r = fit_spline(ball, ellipsoid(ball), o, [&](const std::string& s) { lines.push_back(s); });
  EXPECT_TRUE(r.refinement_max_errors.empty());
  EXPECT_EQ(r.knots.axes, CubedSphereKnots::uniform(4).axes);
  EXPECT_EQ(number_dofs(r.spline).count, number_dofs(cubed_sphere_ball(3, 4)).count);
  ASSERT_GE(lines.size(), 2u);
  EXPECT_EQ(lines[0].rfind("refinement 1:", 0), 0u) << lines[0];
  EXPECT_EQ(lines[1].rfind("refinement 1 dropped:", 0), 0u) << lines[1];
  EXPECT_TRUE(r.valid);
}

TEST(FitSpline, LocalSmoothingRemovesFoldsOfANoisyMapBeforeTheUntangling) {
  // Noise on the interior vertices folds the least-squares fit of the ellipsoid's inverse map
  // where it is strong; raising the penalty there leaves no folds for the untangling.
  const TetMesh ball = ballmap::testing::radial_ball(8);
  RowMatrixX3d source = ellipsoid(ball);
  const double r0 = 0.3;  // the noise is strong inside this radius around a point off the centre
  const Eigen::RowVector3d centre(0.3, 0.2, -0.1);
  for (int v = 0; v < ball.V.rows(); ++v)
    if ((ball.V.row(v) - centre).norm() < r0) source.row(v) += 0.08 * Eigen::RowVector3d(std::sin(7.0 * v), std::cos(11.0 * v), std::sin(13.0 * v));
  SplineFitOptions o = small_fit();
  o.fit.elements = 6;
  o.fit.smoothing = 1e-9;
  o.refinement.above = 0;
  o.surface_above = 0;
  o.improve_below = o.improve_scaled_below = 0;
  // By default a fold region of this size (under 1e-3 of the check points) is left to the untangling.
  std::vector<std::string> plain_lines;
  const SplineFitResult plain = fit_spline(ball, source, o, [&](const std::string& s) { plain_lines.push_back(s); });
  for (const std::string& line : plain_lines) EXPECT_EQ(line.find("local smoothing"), std::string::npos) << line;
  o.local_smoothing.above = 0;
  std::vector<std::string> lines;
  const SplineFitResult smoothed = fit_spline(ball, source, o, [&](const std::string& s) { lines.push_back(s); });
  ASSERT_TRUE(plain.untangle.has_value());
  ASSERT_GT(plain.untangle_points_before, 0);
  std::printf("folded check points before the untangling: %ld without local smoothing, %ld with it\n",
              plain.untangle_points_before, smoothed.untangle_points_before);
  EXPECT_FALSE(smoothed.untangle.has_value());
  EXPECT_TRUE(smoothed.valid);
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines[0].rfind("local smoothing 1:", 0), 0u) << lines[0];
  // The kept round is the one with the fewest folds ("local smoothing N: det J <= 0 at A -> B points").
  long fewest = plain.untangle_points_before;
  int fewest_round = 0, rounds = 0;
  for (const std::string& line : lines) {
    int round = 0;
    long before = 0, after = 0;
    if (std::sscanf(line.c_str(), "local smoothing %d: det J <= 0 at %ld -> %ld", &round, &before, &after) != 3) continue;
    EXPECT_EQ(round, ++rounds) << line;
    if (after < fewest) fewest = after, fewest_round = round;
  }
  EXPECT_EQ(fewest, 0);
  EXPECT_EQ(smoothed.local_smoothing_rounds, fewest_round);
}

TEST(FitSpline, RejectsKnotLinesOnOnePatchNoAttemptsAndUngradedSmoothing) {
  const TetMesh ball = ballmap::testing::radial_ball(4);
  SplineFitOptions o = small_fit();
  o.fit.layout = BallLayout::single;
  o.knot_lines = CubedSphereKnots::uniform(4);
  EXPECT_THROW(fit_spline(ball, ball.V, o), std::invalid_argument);
  SplineFitOptions none = small_fit();
  none.attempts = 0;
  EXPECT_THROW(fit_spline(ball, ball.V, none), std::invalid_argument);
  SplineFitOptions ungraded = small_fit();
  ungraded.local_smoothing.grade = 0.5;  // each element would raise itself without end
  EXPECT_THROW(fit_spline(ball, ball.V, ungraded), std::invalid_argument);
  SplineFitOptions lowering = small_fit();
  lowering.local_smoothing.factor = 0.1;
  EXPECT_THROW(fit_spline(ball, ball.V, lowering), std::invalid_argument);
}
