// SPDX-License-Identifier: GPL-3.0-or-later
// The sphere-map methods behind sphere_map(): the paper's diffusion (Alg. 1), the linear conformal
// map of the punctured sphere with the fold-free polish they share, and the progressive embedding.
#pragma once

#include <vector>

#include "surface_laplacian.h"

namespace ballmap::sphere {

// A map onto S² and the history of the iteration that produced it.
struct SphereIterate {
  RowMatrixX3d X;                // #V by 3 unit vectors
  int iterations = 0;            // accepted Alg. 1 iterations
  std::vector<double> energies;  // eq. 2 after each accepted iteration
};

// Gauss map (Alg. 1 step 1): each vertex to its area-weighted unit normal. #V by 3.
RowMatrixX3d gauss_map(const RowMatrixX3d& V, const RowMatrixX3i& F);

// δ = 1 / (2 max_u Σ_v |k_uv|): the largest eigenvalue of -K is at most 2 max_u Σ_v |k_uv|
// (Gershgorin), so δ λ <= 1 and the explicit step damps every mode without overshoot.
double stable_step(const SurfaceOperator& op);

// Alg. 1 steps 2–4 from X: f ← f + δ Δf^∥, recentre, until |ΔE| < tolerance · E or
// max_iterations.
SphereIterate spherical_diffusion(const SurfaceOperator& op, RowMatrixX3d X, double step,
                                  double tolerance, int max_iterations);

// Alg. 1 steps 2–3 from a fold-free X, accepted (in blocks of a few) only if each lowers the
// energy and they fold no triangle; a rejected block halves δ, and the polish ends after a few
// rejections in a row, when |ΔE| < tolerance · E, or after max_iterations.
SphereIterate fold_free_polish(const SurfaceOperator& op, RowMatrixX3d X, double step,
                               double tolerance, int max_iterations);

// The linear conformal map of the punctured sphere (Angenent, Haker et al. 1999) followed by
// inverse stereographic projection and Möbius centering, punctured at the best-scored faces in
// turn and, if each folds, with a Tutte embedding of positive mean-value weights (Floater 2003);
// returns the first fold-free map (else the one with the fewest folds). #V by 3 unit vectors.
RowMatrixX3d punctured_conformal_map(const SurfaceOperator& op);

// The progressive spherical embedding (Praun & Hoppe, "Spherical parametrization and remeshing",
// ACM SIGGRAPH 2003): the surface is coarsened by half-edge collapses (the edge of least merged
// vertex area first, keeping the link condition) down to a tetrahedron, which is inscribed in S²;
// the collapses are then undone in reverse order, each split vertex placed in its 1-ring without
// folding, relaxed with its neighbours, and every vertex relaxed whenever the vertex count doubles.
// The relaxation lowers the symmetric Dirichlet energy of the flat triangles on S² against
// reference triangles (Smith & Schaefer, "Bijective parameterization with free boundaries",
// SIGGRAPH 2015): the source triangle's shape where it is well shaped, else equilateral, with the
// area its vertices' collapsed areas give (the surface scaled to 4π); it uses op.V, op.F and op.mass.
// The energy is infinite on folded and flat triangles, so no step folds one and
// no triangle's area falls towards zero: unlike a harmonic map, a protrusion of length L and
// radius r is not squeezed by a factor like e^(-L/r). Ends with Möbius centering when it folds
// nothing. Returns #V by 3 unit vectors, fold-free (up to rounding in the orientation tests).
// Throws std::runtime_error if a vertex finds no fold-free position (not expected on a valid
// genus-0 surface).
RowMatrixX3d progressive_sphere_map(const SurfaceOperator& op);

}  // namespace ballmap::sphere
