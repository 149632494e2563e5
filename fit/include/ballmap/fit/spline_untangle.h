// SPDX-License-Identifier: GPL-3.0-or-later
// Untangling a fitted spline volume: Garanzha et al.'s foldover-free energy over its Gauss points,
// minimized by L-BFGS (Ceres) in the interior control points of the merged net, boundary fixed.
#pragma once

#include <Eigen/Core>

#include "ballmap/fit/multipatch.h"

namespace ballmap {

struct SplineUntangleResult {
  bool success = false;  // det J > 0 at every Gauss point after (also when it already was before)
  long points = 0;       // Gauss points
  long nonpositive_before = 0, nonpositive_after = 0;  // Gauss points with det J <= 0
  double min_det_before = 0, min_det_after = 0;        // smallest normalized D (see untangle_spline)
  int free_control_points = 0;  // unknowns: the interior global dofs (3 coordinates each)
  int outer_iterations = 0;     // ε steps
  int lbfgs_iterations = 0;
  double seconds = 0;
};

// If det J_fit <= 0 at some of the n³ Gauss points of every element (n = gauss_points_per_direction,
// 0: p + 1), moves the interior control points of fit's merged net (number_dofs; the functions on
// boundary sides stay fixed, so the boundary surface is unchanged bit for bit, and one unknown per
// global dof, so every patch's copy of an interface control point gets the same value) to minimize
//   E_ε = Σ_g w_g det J_ball(ξ_g) [(1-θ) tr(JᵀJ) / χ(D, ε)^{2/3} + θ (D² + 1) / χ(D, ε)],  θ = 0.8,
// J = J_fit(ξ_g) J_ball(ξ_g)⁻¹ c, c = cbrt(V_ball / V_fit), D = det J,
// with w_g the Gauss weights, χ Garanzha et al.'s regularized det (foldover_free.h) and V_ball,
// V_fit = Σ_g w_g det J the two volumes by the same rule (V_fit depends on the boundary only, so
// it stays fixed): D = (det J_fit / det J_ball) / (V_fit / V_ball) is the local volume ratio of
// the fit over the ball layout relative to the mean, dimensionless, 1 where volume is preserved
// up to that constant. ε continuation as flipfix's untangle: ε = 1 first, Garanzha et al.'s rule
// (garanzha_eps) after each solve that leaves some D <= 0, then ε = 0 (the barrier, +∞ unless
// every D > 0) until E decreases by less than 10⁻³ relatively; the latest state with every D > 0
// is kept. Within time_limit_seconds (checked between and inside L-BFGS solves). A spline with
// every D > 0 is returned untouched; if no state with every D > 0 is found, the final one is
// written back if it has fewer points with D <= 0 than the input, else fit is left unchanged. fit and ball: the same bases patch by patch (a fit and its ball layout).
// det J > 0 is enforced at these Gauss points only: a denser sample may still find det J <= 0
// (fandisk fitted with smoothing 0: 198 -> 0 at 4³ points per element, 409 -> 19 at 5³).
// Throws std::invalid_argument on mismatched multipatches or det J_ball <= 0 at a Gauss point.
SplineUntangleResult untangle_spline(Multipatch& fit, const Multipatch& ball, int gauss_points_per_direction = 0,
                                     double time_limit_seconds = 60);

// E_ε of untangle_spline at fit's control points and, with gradient non-null, dE/dx (resized to
// 3 × the interior global dofs of number_dofs(fit), in global order, xyz each): for tests.
double spline_untangle_energy(const Multipatch& fit, const Multipatch& ball, double eps, int gauss_points_per_direction,
                              Eigen::VectorXd* gradient);

}  // namespace ballmap
