// SPDX-License-Identifier: GPL-3.0-or-later
// Semi-discrete OMT (Alg. 3): cell masses at convergence, the partition of the ball at every
// iteration, quadratic convergence, exact cases (Voronoi, cube), damping, hidden points, determinism.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include <tbb/global_control.h>

#include "ballmap/core/geometry.h"
#include "ballmap/core/normalize.h"
#include "ballmap/examples/shapes.h"
#include "ballmap/io/implicit_mesher.h"
#include "ballmap/param/omt.h"

using namespace ballmap;
using Eigen::Vector3d;
using Eigen::VectorXd;

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kBallVolume = 4 * kPi / 3;

RowMatrixX3d points_in_ball(int n, double radius, const Vector3d& centre, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  RowMatrixX3d P(n, 3);
  for (int k = 0; k < n;) {
    const Vector3d x(u(rng), u(rng), u(rng));
    if (x.squaredNorm() < 1) P.row(k++) = (centre + radius * x).transpose();
  }
  return P;
}

VectorXd random_masses(int n, double lo, double hi, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(lo, hi);
  VectorXd A(n);
  for (int k = 0; k < n; ++k) A[k] = u(rng);
  return A;
}

VectorXd rescaled(const VectorXd& A) { return A * (kBallVolume / A.sum()); }

double max_rel_error(const VectorXd& w, const VectorXd& A) {
  return ((w - A).array().abs() / A.array()).maxCoeff();
}

// Runs the solver, checking at every iteration that the cells tile the ball and that no cell is empty.
OmtResult solve_checked(const RowMatrixX3d& P, const VectorXd& A, const OmtOptions& options = {}) {
  std::vector<OmtIteration> seen;
  const OmtResult r = semi_discrete_omt(P, A, options, [&](const OmtIteration& it) { seen.push_back(it); });
  EXPECT_EQ(seen.size(), r.history.size());
  for (const OmtIteration& it : seen) {
    EXPECT_NEAR(it.total_volume, kBallVolume, 1e-12) << "iteration " << it.iteration;
    EXPECT_EQ(it.empty_cells, 0) << "iteration " << it.iteration;
  }
  return r;
}

// The properties of a converged solution: masses, the partition of the ball and of its sphere,
// ∫_B x = 0, cells and sphere centroids inside the ball / on the sphere.
void expect_solution(const OmtResult& r, const VectorXd& A, double tolerance) {
  ASSERT_TRUE(r.converged);
  EXPECT_LE(r.max_rel_error, tolerance);
  EXPECT_LE(max_rel_error(r.volumes, rescaled(A)), tolerance);
  EXPECT_EQ(r.empty_cells, 0);
  EXPECT_NEAR(r.volumes.sum(), kBallVolume, 1e-12);
  EXPECT_NEAR(r.sphere_areas.sum(), 4 * kPi, 1e-11);
  EXPECT_NEAR(r.heights.sum(), 0, 1e-12 * r.heights.size());
  const Vector3d moment = (r.centroids.array().colwise() * r.volumes.array()).colwise().sum().transpose();
  EXPECT_LT(moment.norm(), 1e-12);
  EXPECT_LE(r.centroids.rowwise().norm().maxCoeff(), 1);
  for (int u = 0; u < r.sphere_areas.size(); ++u)
    EXPECT_NEAR(r.sphere_centroids.row(u).norm(), r.sphere_areas[u] > 0 ? 1 : 0, 1e-12);
}

// Newton's quadratic convergence: once the error is small, e_{k+1} <= C e_k² (full steps).
void expect_quadratic_tail(const OmtResult& r) {
  int checked = 0;
  for (std::size_t k = 1; k < r.history.size(); ++k) {
    const double e0 = r.history[k - 1].max_rel_error, e1 = r.history[k].max_rel_error;
    if (e0 > 1e-2 || e1 < 1e-11) continue;  // before the quadratic phase; at rounding level
    EXPECT_EQ(r.history[k].step, 1);
    EXPECT_LE(e1, 100 * e0 * e0) << "iteration " << k;
    ++checked;
  }
  EXPECT_GE(checked, 1);
}

TEST(Omt, RandomPointsRandomMasses) {
  std::mt19937_64 rng(7);
  const RowMatrixX3d P = points_in_ball(2000, 1, Vector3d::Zero(), rng);
  const VectorXd A = random_masses(2000, 0.2, 1.8, rng);
  OmtOptions options;
  options.tolerance = 1e-10;
  const OmtResult r = solve_checked(P, A, options);
  expect_solution(r, A, 1e-10);
  expect_quadratic_tail(r);
  EXPECT_LE(r.iterations, 20);
}

TEST(Omt, EllipsoidMeshVertices) {
  const TetMesh mesh = normalized(make_example("ellipsoid"));
  const RowMatrixX3d P = mesh.V / mesh.V.rowwise().norm().maxCoeff();
  const VectorXd A = vertex_masses(mesh);
  const OmtResult r6 = solve_checked(P, A);
  expect_solution(r6, A, 1e-6);
  EXPECT_LE(r6.iterations, 20);

  OmtOptions tight;
  tight.tolerance = 1e-10;
  const OmtResult r10 = solve_checked(P, A, tight);
  expect_solution(r10, A, 1e-10);
  EXPECT_LE(r10.iterations, r6.iterations + 2);
  expect_quadratic_tail(r10);
}

// A ball meshed from edge length 8e-4 at a point of its surface to 0.25 far from it (sizes 300:1,
// masses over seven decades, the smallest on the sphere): converges with full Newton steps, the
// small cells' masses as well as the big ones'. (A Newton direction solved to a Euclidean residual,
// or a damping that watches the Euclidean norm, stalls here.)
TEST(Omt, GradedMeshVerticesWithMassesOverSevenDecades) {
  ImplicitMeshingOptions o;
  const Vector3d spot(1, 0, 0);
  o.size_field = [&](const Vector3d& x) { return std::min(0.25, 8e-4 + 0.3 * (x - spot).norm()); };
  const TetMesh mesh = normalized(mesh_implicit(example_shape("ball"), o));
  const RowMatrixX3d P = mesh.V / mesh.V.rowwise().norm().maxCoeff();
  const VectorXd A = vertex_masses(mesh);
  ASSERT_GT(A.maxCoeff() / A.minCoeff(), 1e7);
  const OmtResult r6 = solve_checked(P, A);
  expect_solution(r6, A, 1e-6);
  EXPECT_LE(r6.iterations, 8);
  for (std::size_t k = 1; k < r6.history.size(); ++k) EXPECT_EQ(r6.history[k].step, 1) << "iteration " << k;
}

TEST(Omt, VoronoiMassesConvergeAtTheStart) {
  std::mt19937_64 rng(3);
  const RowMatrixX3d P = points_in_ball(500, 0.9, Vector3d::Zero(), rng);
  const VectorXd h0 = -0.5 * P.rowwise().squaredNorm();
  const BallPowerCells voronoi = ball_power_cells(P, h0);
  ASSERT_EQ(voronoi.empty_cells, 0);
  const OmtResult r = solve_checked(P, voronoi.volumes);
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.iterations, 0);
  EXPECT_LE(r.max_rel_error, 1e-12);
  const VectorXd centred = h0.array() - h0.mean();
  EXPECT_LE((r.heights - centred).cwiseAbs().maxCoeff(), 1e-15);
}

// 8 sites at the corners of a cube centred at 0 with equal masses: the cells are the 8 octants of
// the ball, volume π/6, centroid (±3/8, ±3/8, ±3/8) (a hemisphere's centroid is 3/8 from its
// plane), spherical face of area π/2 centred on the diagonal. The sites are co-spherical: a
// degenerate regular triangulation.
TEST(Omt, CubeCornersGiveOctants) {
  RowMatrixX3d P(8, 3);
  for (int k = 0; k < 8; ++k) P.row(k) = 0.4 * Vector3d(k & 1 ? 1 : -1, k & 2 ? 1 : -1, k & 4 ? 1 : -1).transpose();
  const OmtResult r = solve_checked(P, VectorXd::Ones(8));
  ASSERT_TRUE(r.converged);
  for (int k = 0; k < 8; ++k) {
    const Vector3d s = P.row(k).transpose().cwiseSign();
    EXPECT_NEAR(r.volumes[k], kPi / 6, 1e-13);
    EXPECT_LE((r.centroids.row(k).transpose() - 3.0 / 8 * s).norm(), 1e-13);
    EXPECT_NEAR(r.sphere_areas[k], kPi / 2, 1e-13);
    EXPECT_LE((r.sphere_centroids.row(k).transpose() - s / std::sqrt(3.0)).norm(), 1e-13);
  }
}

// Sites all in one plane (a regular triangulation of dimension 2): 4 at the corners of a square
// centred at 0 give the 4 quarter-ball wedges (volume π/3, centroid 3√2/8 along the corner's
// direction), from unequal start heights too; 2 sites give the two half-balls.
TEST(Omt, CoplanarSitesGiveWedges) {
  RowMatrixX3d P(4, 3);
  P << 0.3, 0.3, 0, -0.3, 0.3, 0, -0.3, -0.3, 0, 0.3, -0.3, 0;
  OmtOptions options;
  options.tolerance = 1e-12;
  options.initial_heights = VectorXd::LinSpaced(4, 0, 0.05);
  const OmtResult r = solve_checked(P, VectorXd::Ones(4), options);
  ASSERT_TRUE(r.converged);
  for (int k = 0; k < 4; ++k) {
    EXPECT_NEAR(r.volumes[k], kPi / 3, 1e-12);
    const Vector3d direction = P.row(k).transpose().normalized();
    EXPECT_LE((r.centroids.row(k).transpose() - 3 * std::sqrt(2.0) / 8 * direction).norm(), 1e-10);
  }
  RowMatrixX3d Q(2, 3);
  Q << 0.5, 0, 0, -0.5, 0, 0;
  const OmtResult half = solve_checked(Q, VectorXd::Ones(2));
  ASSERT_TRUE(half.converged);
  for (int k = 0; k < 2; ++k) {
    EXPECT_NEAR(half.volumes[k], 2 * kPi / 3, 1e-13);
    EXPECT_NEAR(half.centroids(k, 0), k == 0 ? 3.0 / 8 : -3.0 / 8, 1e-13);
  }
}

// The same octants reached from unequal start heights: Newton has to move.
TEST(Omt, CubeCornersFromAnUnequalStart) {
  RowMatrixX3d P(8, 3);
  for (int k = 0; k < 8; ++k) P.row(k) = 0.4 * Vector3d(k & 1 ? 1 : -1, k & 2 ? 1 : -1, k & 4 ? 1 : -1).transpose();
  OmtOptions options;
  options.tolerance = 1e-12;
  options.initial_heights = VectorXd::LinSpaced(8, 0, 0.05);
  const OmtResult r = solve_checked(P, VectorXd::Ones(8), options);
  ASSERT_TRUE(r.converged);
  EXPECT_GE(r.iterations, 2);
  for (int k = 0; k < 8; ++k) EXPECT_NEAR(r.volumes[k], kPi / 6, 1e-12);
  EXPECT_LE(r.heights.cwiseAbs().maxCoeff(), 1e-12);
}

// A tight cluster holding most of the mass: the full Newton step would empty cells, the damping
// halves it and the solve still converges with every cell non-empty.
TEST(Omt, DampingOnAHardCase) {
  std::mt19937_64 rng(11);
  RowMatrixX3d P(300, 3);
  P.topRows(100) = points_in_ball(100, 0.03, Vector3d(0.6, 0.2, 0), rng);
  P.bottomRows(200) = points_in_ball(200, 1, Vector3d::Zero(), rng);
  VectorXd A(300);
  A.head(100) = random_masses(100, 1, 10, rng);
  A.tail(200) = random_masses(200, 0.001, 0.01, rng);
  const OmtResult r = solve_checked(P, A);
  expect_solution(r, A, 1e-6);
  double min_step = 1;
  for (const OmtIteration& it : r.history)
    if (it.iteration > 0) min_step = std::min(min_step, it.step);
  EXPECT_LT(min_step, 1);
  EXPECT_GT(r.evaluations, r.iterations + 1);  // rejected trial steps
}

// A cluster squeezed 100 times tighter, as a harmonic map squeezes a thin part of the solid: the
// first admissible step is tiny. Every step is a power of two; the step search finds the first one
// by galloping and bisection on the exponent, in a few diagrams per halving of the distance rather
// than one diagram per halving of the step.
TEST(Omt, TinyFirstStepFoundByBisection) {
  std::mt19937_64 rng(11);
  RowMatrixX3d P(300, 3);
  P.topRows(100) = points_in_ball(100, 3e-4, Vector3d(0.6, 0.2, 0), rng);
  P.bottomRows(200) = points_in_ball(200, 1, Vector3d::Zero(), rng);
  VectorXd A(300);
  A.head(100) = random_masses(100, 1, 10, rng);
  A.tail(200) = random_masses(200, 0.001, 0.01, rng);
  const OmtResult r = solve_checked(P, A);
  expect_solution(r, A, 1e-6);
  ASSERT_GE(r.history.size(), 2u);
  const double first = r.history[1].step;
  EXPECT_LT(first, 0x1p-8);
  for (std::size_t k = 1; k < r.history.size(); ++k) EXPECT_EQ(std::exp2(std::round(std::log2(r.history[k].step))), r.history[k].step);
  // Halving from 1 would take -log2(first) + 1 diagrams for the first step alone.
  const int first_exponent = static_cast<int>(-std::log2(first));
  EXPECT_LT(r.evaluations, 2 * r.iterations + 2 * static_cast<int>(std::log2(first_exponent)) + 4);
  EXPECT_LT(r.evaluations - r.iterations, first_exponent);
}

// Start heights under which the central site is hidden (no vertex of the regular triangulation):
// its cell is empty, so the solver starts from the Voronoi diagram instead and converges.
TEST(Omt, HiddenPointAtTheStart) {
  RowMatrixX3d P(7, 3);
  P.row(0) = Vector3d::Zero().transpose();
  for (int k = 0; k < 6; ++k) P.row(k + 1) = 0.5 * (k % 2 ? -1.0 : 1.0) * Vector3d::Unit(k / 2).transpose();
  VectorXd h = VectorXd::Zero(7);
  h[0] = -1;
  const BallPowerCells start = ball_power_cells(P, h);
  EXPECT_EQ(start.hidden_points, 1);
  EXPECT_EQ(start.empty_cells, 1);
  EXPECT_EQ(start.volumes[0], 0);
  EXPECT_NEAR(start.volumes.sum(), kBallVolume, 1e-13);

  OmtOptions options;
  options.initial_heights = h;
  const VectorXd A = VectorXd::LinSpaced(7, 1, 2);
  const OmtResult r = solve_checked(P, A, options);
  expect_solution(r, A, 1e-6);
}

// A site far outside the ball, whose Voronoi cell misses it (Alg. 3's start has an empty cell):
// the start pulls the points into the ball; the far site still gets its mass.
TEST(Omt, PointOutsideTheBall) {
  std::mt19937_64 rng(5);
  RowMatrixX3d P(41, 3);
  P.topRows(40) = points_in_ball(40, 0.9, Vector3d::Zero(), rng);
  P.row(40) = Vector3d(0, 0, 3).transpose();
  const BallPowerCells voronoi = ball_power_cells(P, -0.5 * P.rowwise().squaredNorm());
  EXPECT_EQ(voronoi.volumes[40], 0);
  const VectorXd A = random_masses(41, 0.5, 1.5, rng);
  const OmtResult r = solve_checked(P, A);
  expect_solution(r, A, 1e-6);
}

TEST(Omt, SameBitsForOneAndTwoThreads) {
  std::mt19937_64 rng(13);
  const RowMatrixX3d P = points_in_ball(3000, 1, Vector3d::Zero(), rng);
  const VectorXd A = random_masses(3000, 0.5, 1.5, rng);
  auto solve_with = [&](int threads) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    return semi_discrete_omt(P, A);
  };
  const OmtResult one = solve_with(1), two = solve_with(2);
  ASSERT_TRUE(one.converged);
  EXPECT_EQ(one.iterations, two.iterations);
  EXPECT_TRUE(one.heights == two.heights);
  EXPECT_TRUE(one.volumes == two.volumes);
  EXPECT_TRUE(one.centroids == two.centroids);
  EXPECT_TRUE(one.sphere_centroids == two.sphere_centroids);
  EXPECT_TRUE(one.sphere_areas == two.sphere_areas);
  for (std::size_t k = 0; k < one.history.size(); ++k)
    EXPECT_EQ(one.history[k].max_rel_error, two.history[k].max_rel_error);
}

TEST(Omt, PointsCloserThanRoundingEndUnconvergedWithoutThrowing) {
  // Distinct points a few ulps apart (as a harmonic map's squeezed tip gives them): their Voronoi
  // cells are thinner than rounding, so the damped Newton cannot start. That is a result, not an error.
  std::mt19937_64 rng(7);
  RowMatrixX3d P = points_in_ball(200, 0.9, Vector3d::Zero(), rng);
  for (int k = 1; k <= 3; ++k) P.row(k) = P.row(0) + Eigen::RowVector3d(k * 1e-16, 0, 0);
  const OmtResult r = semi_discrete_omt(P, VectorXd::Ones(200));
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.iterations, 0);
  EXPECT_GT(r.empty_cells, 0);
  EXPECT_GT(r.max_rel_error, 0.5);
  ASSERT_EQ(r.history.size(), 1u);
  EXPECT_EQ(r.history[0].empty_cells, r.empty_cells);
}

TEST(Omt, RejectsBadInput) {
  RowMatrixX3d P(3, 3);
  P << 0, 0, 0, 0.5, 0, 0, 0, 0.5, 0;
  EXPECT_THROW(semi_discrete_omt(P, VectorXd::Ones(2)), std::invalid_argument);
  EXPECT_THROW(semi_discrete_omt(P, Eigen::Vector3d(1, 0, 1)), std::invalid_argument);
  EXPECT_THROW(semi_discrete_omt(P, Eigen::Vector3d(1, NAN, 1)), std::invalid_argument);
  RowMatrixX3d Q = P;
  Q.row(2) = Q.row(0);
  EXPECT_THROW(semi_discrete_omt(Q, VectorXd::Ones(3)), std::invalid_argument);
  Q.row(2) << 0, INFINITY, 0;
  EXPECT_THROW(semi_discrete_omt(Q, VectorXd::Ones(3)), std::invalid_argument);
  OmtOptions options;
  options.initial_heights = VectorXd::Zero(2);
  EXPECT_THROW(semi_discrete_omt(P, VectorXd::Ones(3), options), std::invalid_argument);
}

}  // namespace
