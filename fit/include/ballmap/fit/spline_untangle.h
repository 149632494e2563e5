// SPDX-License-Identifier: GPL-3.0-or-later
// Untangling a fitted spline volume: Garanzha et al.'s foldover-free energy over its Gauss points
// and the folded part of spline_quality's samples (an active set), minimized by L-BFGS (Ceres) in
// the control points near the folds (growing neighbourhoods; the boundary ones, anchored, last);
// then the same energy's barrier raises a valid fit where it comes close to collapse.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "ballmap/core/multipatch.h"
#include "ballmap/fit/spline_quality.h"

namespace ballmap {

// Work limits of untangle_spline and improve_spline, in points at which J_fit is evaluated
// (active check points cost more than the sum-factorized Gauss points).
inline constexpr long kUntangleWork = 3'000'000'000;
inline constexpr long kImproveWork = 500'000'000;

struct SplineUntangleResult {
  bool success = false;  // det J > 0 at every check point after (also when it already was before)
  long points = 0;       // checked Gauss points
  long nonpositive_before = 0, nonpositive_after = 0;  // checked Gauss points with det J <= 0
  double min_det_before = 0, min_det_after = 0;        // smallest normalized D over the checked Gauss points (see untangle_spline)
  long node_points = 0;                                // det J interpolation nodes checked
  long node_nonpositive_before = 0, node_nonpositive_after = 0;  // nodes with det J <= 0
  double min_node_det_before = 0, min_node_det_after = 0;        // smallest D there (where det J_ball > 0)
  long active_points = 0;       // check points in the energy in the last round
  int active_set_updates = 0;   // solves after which new check points joined the energy
  int rounds = 0;               // neighbourhoods of the folds tried (the last may be the whole interior)
  int free_control_points = 0;  // unknowns of the last round: interior global dofs (3 coordinates each)
  int outer_iterations = 0;     // solves (ε steps), all rounds
  int boundary_moved = 0;       // boundary control points (global dofs) moved by the boundary rounds
  double boundary_max_move = 0;  // the largest such move (model units)
  int lbfgs_iterations = 0;
  long work = 0;  // points at which J_fit was evaluated (kUntangleWork's unit)
  double seconds = 0;
};

// If det J_fit <= 0 at some of the check points, the n³ Gauss points of every element
// (n = gauss_points_per_direction, 0: 3p/2 + 1 as spline_quality) and the det J interpolation
// nodes of every patch (jacobian_nodes of node_intervals per element, 0: 3p - 1 as
// spline_quality; with the coordinates of extra_points added to their patch's node lists, so the
// grid holds them: the certificate's negative_points, folds between the nodes), moves control points of fit's merged net (number_dofs: one unknown per
// global dof, so every patch's copy of an interface control point gets the same value).
//
// Rounds. Each frees the control points whose functions are nonzero within k elements (in the
// element grid of the patch) of an element with a folded check point, as they are when it starts:
// the interior ones for k = 1 (with at most half the work limit), then the interior and boundary
// ones for k = 1, 2, 4 (half the work left each, the last all of it); a round with the unknowns of
// the one before is skipped, and the rest of the net stays bit for bit. A fold is local and a
// fitted net is mostly valid, so the rounds solve small problems and what is far from the folds
// keeps the least-squares fit. The boundary rounds are for the folds that come with the fitted boundary
// surface (at the Gauss points next to the sphere, where no interior control point lifts them);
// only they change the boundary surface, near those folds: each free boundary control point P is
// tied to its fitted position P₀ by W |P - P₀|² / h², h = cbrt(V_fit / elements), W = 100 V_ball /
// elements (moving it by h/10 costs about an undistorted element's energy), and the check nodes
// on the sphere in the round's elements join the energy (they are no longer held by the
// Gauss points below them).
//
// Energy. In a round the free control points minimize
//   E_ε = Σ_g w_g det J_ball(ξ_g) e_ε(J(ξ_g)) + Σ_{a ∈ A} w_a det J_ball(ξ_a) e_ε(J(ξ_a)) (+ the ties),
//   e_ε(J) = (1-θ) tr(JᵀJ) / χ(D, ε)^{2/3} + θ (D² + 1) / χ(D, ε),  θ = 0.8,
// J = J_fit J_ball⁻¹ c, c = cbrt(V_ball / V_fit), D = det J,
// with ξ_g, w_g the (p+1)³ Gauss points of every element where a free function is nonzero (the
// other terms are constant) and their weights, χ Garanzha et al.'s regularized det
// (foldover_free.h) and V_ball, V_fit = Σ_g w_g det J the two volumes by that rule for the fit as
// given: D = (det J_fit / det J_ball) / (V_fit / V_ball) is the local volume ratio of the fit over
// the ball layout relative to the mean, dimensionless, 1 where volume is preserved up to that
// constant. A is an active set of check points of the round's elements, each weighted like a mean
// Gauss point ξ_g of its element (w_a = its parameter volume / (p+1)³): it starts as the check
// points with D <= 0.05 (and det J_ball > 0); both check grids are evaluated after every L-BFGS
// solve (at most 100 iterations), and after a solve that leaves every D of the energy > 0 their
// new points with D <= 0.05 join A.
//
// Continuation. ε as flipfix's untangle, but from Garanzha et al.'s first ε = sqrt(10⁻¹² + 0.04
// min(D_min, 0)²) (D_min over the points of the energy), so a nearly valid fit is not smoothed
// away: after each solve that leaves some D <= 0 in the energy Garanzha et al.'s rule
// (garanzha_eps), else ε = 0 (the barrier, +∞ unless every D in the energy > 0; the first ε again
// when new folded points join A). A round goes on with the last round's ε if that is smaller than
// its first ε. A round ends three solves after the first state with det J > 0 at every check point
// (they raise the smallest D; the latest valid state is kept; then untangling ends), when at ε = 0
// E decreases by less than 10⁻³ relatively and no new point joins A, after 10 solves without
// progress (fewer folded check points than ever, or fewer folded points of the energy than before
// in the round: deep folds unfold through states with more shallow ones), after 100 solves, or at
// its work. The next round starts from its latest state, unless the round's state with the fewest
// folded check points had the larger smallest D. Untangling ends at work_limit (checked between
// solves and after each L-BFGS iteration).
//
// Work is counted, not time: the points at which J_fit is evaluated (energy terms and check
// points, once per evaluation), so the result does not depend on the machine or its load.
//
// So on success det J > 0 holds at exactly the points spline_quality samples with the same n and
// node intervals (up to rounding: det J is evaluated by sum factorization here); in between only
// spline_quality's certificate can tell (at the default nodes det J's values there determine it); with
// n = p + 1 the checked Gauss points are the energy's and never join A. A spline with det J > 0 at
// every check point is returned untouched; otherwise the state after a solve with the fewest check
// points with det J <= 0 (the latest of equals) is written back if it has fewer than the input,
// else fit is left unchanged. fit and ball: the same bases patch by patch (a fit and its ball
// layout; ball's boundary sides are the sphere). Check points where det J_ball <= 0 (the
// single-patch layout's edges) never enter the energy. Throws std::invalid_argument on mismatched
// multipatches or det J_ball <= 0 at a Gauss point.
SplineUntangleResult untangle_spline(Multipatch& fit, const Multipatch& ball, int gauss_points_per_direction = 0,
                                     int node_intervals = 0, long work_limit = kUntangleWork,
                                     const std::vector<PatchPoint>& extra_points = {});

// The elements holding a point of spline_quality's check grids (its default Gauss points and det J
// nodes) where det J_fit <= 0 and det J_ball > 0: marked[p][i + n_u (j + n_v k)] = 1 for element
// (i, j, k) of patch p, as ElementFactors; and how many such points (folded). fit and ball as
// untangle_spline takes them; throws what it throws on mismatched multipatches.
struct FoldedElements {
  std::vector<std::vector<char>> marked;
  long folded = 0;
};
FoldedElements folded_elements(const Multipatch& fit, const Multipatch& ball);

// Folds between the check points: while det J > 0 at every check point of spline_quality but its
// certificate proves elements negative, their points with det J <= 0 (negative_points, gathered
// over the rounds) join untangle_spline's node grid and it runs again (work_limit per round), at
// most `rounds` times. quality: spline_quality(fit, ball, reference_volume) on entry, updated.
struct CertificateRepairResult {
  int rounds = 0;
  long negative_before = 0, negative_after = 0;  // elements proved negative
  long work = 0;
  double seconds = 0;
};
CertificateRepairResult untangle_between_nodes(Multipatch& fit, const Multipatch& ball, double reference_volume,
                                               SplineQuality& quality, int rounds = 3, long work_limit = kUntangleWork);

// Quality improvement of a valid fit (det J > 0 at every check point of untangle_spline's
// defaults), in two stages. First the interior control points whose functions are nonzero within
// one element of a check point with D <= below minimize untangle_spline's E_0 (ε = 0: the
// barrier, the energy +∞ where some D <= 0) over the Gauss points of their elements and an active
// set of the check points there: those low points at first. Then, if some point has D <= below or
// a scaled Jacobian det J_fit / (|J_u| |J_v| |J_w|) <= scaled_below, the same from there for the
// control points near those points, the boundary ones among them too, tied to their positions as in
// untangle_spline's boundary rounds (moving one by h/10 costs about an undistorted element's
// energy), and the nodes on the sphere in their elements in the energy: next to the sphere only
// they can lift a skewed element. This stage adds to E_0 a floor on the scaled Jacobian s at every
// point of the energy, w (scaled_below / s - 1)² where s < scaled_below (w the point's weight in
// E_0), and the skewed points join the energy. Each stage: L-BFGS solves (at most 100 iterations
// each); after each solve both check grids are evaluated: a check point folded outside the energy
// joins it and the solve is undone; new points with D <= below (and, in the second stage, with a
// scaled Jacobian <= scaled_below) join it. It ends when a solve lowers E by less than 10⁻³
// relatively and no point joins, when a fold would need no new point, or at work_limit
// (untangle_spline's unit; the second stage has what the first left). Its latest valid state is
// written back if it raises the smallest D over the check points or spline_quality's smallest
// scaled Jacobian, lowers neither (D not below min(D before, below)) and spline_quality's
// certificate finds no more negative elements; every other control point stays bit for bit. E_0
// is smallest where J is a similarity of volume ratio 1 relative to the ball layout, where the
// scaled Jacobian is the layout's; the floor lifts the parametric scaled Jacobian itself where E_0
// alone would trade it for volume. A fit with det J <= 0 somewhere, or with every D > below and
// every scaled Jacobian > scaled_below, is left untouched.
struct SplineImproveResult {
  bool improved = false;
  double min_det_before = 0, min_det_after = 0;        // smallest D over both check grids
  double min_scaled_before = 0, min_scaled_after = 0;  // smallest scaled Jacobian (after: of the state tried)
  int free_control_points = 0;
  int boundary_moved = 0;        // boundary control points (global dofs) moved, if written back
  double boundary_max_move = 0;  // the largest such move (model units)
  long active_points = 0;  // check points in the energy at the end
  int solves = 0;
  long work = 0;
  double seconds = 0;
};
// quality: spline_quality(fit, ball, reference_volume) on entry; replaced by the written-back
// state's when the fit changes.
SplineImproveResult improve_spline(Multipatch& fit, const Multipatch& ball, double reference_volume, SplineQuality& quality,
                                   double below = 0.05, double scaled_below = 0.05, long work_limit = kImproveWork);

// E_ε of untangle_spline at fit's control points with A = every node of the jacobian_nodes grid of
// node_intervals per element where det J_ball > 0 (0: A empty, the Gauss points only) and,
// with gradient non-null, dE/dx (resized to 3 × the interior global dofs of number_dofs(fit), in
// global order, xyz each): for tests.
double spline_untangle_energy(const Multipatch& fit, const Multipatch& ball, double eps, int node_intervals,
                              Eigen::VectorXd* gradient);

}  // namespace ballmap
