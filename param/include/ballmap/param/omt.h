// SPDX-License-Identifier: GPL-3.0-or-later
// Semi-discrete optimal transport from the uniform measure on the unit ball to weighted
// points (Alg. 3, §3.3 and §4.3): power diagram restricted to the ball, damped Newton on the heights.
#pragma once

#include <functional>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "ballmap/core/tet_mesh.h"

namespace ballmap {

struct OmtOptions {
  double tolerance = 1e-6;  // stop when max_u |w_u - A_u| / A_u <= tolerance
  int max_iterations = 100;
  int threads = 0;          // 0: TBB's default
  // Start heights (#P; empty: Alg. 3's h_u = -|p_u|²/2, the Voronoi diagram). A start that leaves
  // some cell empty is replaced by the Voronoi diagram of the points pulled into the ball (see
  // semi_discrete_omt).
  Eigen::VectorXd initial_heights;
};

struct OmtIteration {
  int iteration = 0;
  double max_rel_error = 0, rms_rel_error = 0;  // over cells, |w_u - A_u| / A_u
  double step = 0;                              // damped Newton step 2^-k that led here (0 at the start)
  int empty_cells = 0;                          // cells with zero volume (hidden points)
  double total_volume = 0;                      // Σ_u w_u: 4π/3 up to rounding
  double seconds = 0;                           // elapsed since the start of the solve
};

struct OmtResult {
  Eigen::VectorXd heights;     // h_u of eq. 14 (the paper's convention), sum zero
  Eigen::VectorXd volumes;     // w_u(h) = vol(W_u(h) ∩ D³)
  RowMatrixX3d centroids;      // centroid of W_u(h) ∩ D³ (#P by 3)
  RowMatrixX3d sphere_centroids;  // normalized ∫ x dA over W_u ∩ S² (zero rows where the cell misses S²)
  Eigen::VectorXd sphere_areas;   // area of W_u ∩ S²
  bool converged = false;
  int iterations = 0;          // Newton steps taken
  double max_rel_error = 0, rms_rel_error = 0;
  int empty_cells = 0;
  std::vector<OmtIteration> history;  // the start, then one entry per Newton step
  int evaluations = 0;         // power diagrams computed, with the rejected trial steps
  int reused_triangulations = 0;  // evaluations that kept the previous regular triangulation
  double seconds = 0;
  double triangulation_seconds = 0;  // regular triangulations and their adjacency (CGAL)
  double cells_seconds = 0;          // the cells cut by the ball (ball_cell, in parallel)
  double solve_seconds = 0;          // Hessian assembly and the Newton systems (preconditioned CG)
};

// Points P (#P by 3, distinct, normally inside the unit ball) with masses A (#P, positive; they
// are rescaled to sum exactly to 4π/3, their sum after eq. 28 on a normalized mesh up to
// rounding). Finds heights h with vol(W_u(h) ∩ D³) = A_u for every u (eq. 19) by the damped Newton
// method of Kitagawa, Mérigot and Thibert (J. Eur. Math. Soc. 2019) on the convex energy of eq. 21
// (gradient eq. 26, Hessian eq. 27), which converges globally, keeps every cell's mass above
// ε₀ = ½ min(min_u w_u(h⁰), min_u A_u) and ends quadratically. Its damping measures the residual
// as the stopping test does, max_u |w_u - A_u| / A_u: each step 2^-k shrinks that by (1 - 2^-k/2).
// A step first aims the cells that must grow at what Newton's method on their size w^(1/3) reaches
// (not at their masses, past which the linear model throws small cells) and, where that gives no
// step of 1/8 or more, is KMT's plain Newton step; near the solution the two agree.
// The start h⁰ is options.initial_heights or Alg. 3's h_u = -|p_u|²/2. If some cell of it is empty
// (points outside the ball whose Voronoi cells miss it, or a start that hides points), it becomes
// h_u = -t |p_u|²/2 with t = 1 / max_u |p_u|: the Voronoi diagram of the points t p_u, all in the
// closed ball, so that every cell holds a piece of the ball around its point. If that start still
// has empty cells (points closer than rounding), no Newton step is taken: the result is the start,
// converged = false, empty_cells > 0.
// progress, if set, is called after every iteration. The output is the same, bit for bit, for any
// number of threads. Throws std::invalid_argument on bad input (sizes, non-finite values,
// non-positive masses, coincident points).
OmtResult semi_discrete_omt(const RowMatrixX3d& P, const Eigen::VectorXd& A, const OmtOptions& options = {},
                            const std::function<void(const OmtIteration&)>& progress = {});

// The points of P (#P by 3) equal to an earlier one: pairs (a, b), a < b, P.row(a) == P.row(b), a
// the first point of its value, sorted by b (one pair per point that repeats another).
std::vector<std::pair<int, int>> coincident_points(const RowMatrixX3d& P);

// The power cells W_u(h) ∩ D³ of the heights h (eqs. 14-17).
struct BallPowerCells {
  Eigen::VectorXd volumes;          // w_u(h), #P
  RowMatrixX3d centroids;           // #P by 3; zero rows for empty cells
  RowMatrixX3d sphere_centroids;    // as in OmtResult
  Eigen::VectorXd sphere_areas;     // #P
  int empty_cells = 0;              // cells of zero volume (hidden points and cells missing the ball)
  int hidden_points = 0;            // points that are no vertex of the regular triangulation
};

// P #P by 3 distinct points, heights #P. Throws std::invalid_argument on bad input.
BallPowerCells ball_power_cells(const RowMatrixX3d& P, const Eigen::VectorXd& heights, int threads = 0);

}  // namespace ballmap
