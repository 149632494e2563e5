// SPDX-License-Identifier: GPL-3.0-or-later
// The whole spline fit of an inverse ball map as one call: knot lines, least squares, untangling,
// certificate repair, quality and surface passes, and the verdict (det J > 0 proved everywhere).
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "ballmap/core/tet_mesh.h"
#include "ballmap/fit/boundary_error.h"
#include "ballmap/fit/cubed_sphere.h"
#include "ballmap/core/multipatch.h"
#include "ballmap/fit/spline_fit.h"
#include "ballmap/fit/spline_quality.h"
#include "ballmap/fit/spline_untangle.h"
#include "ballmap/fit/surface_fit.h"

namespace ballmap {

// Every default of the fit in one place; lengths are relative to the bounding-box diagonal of the
// source positions.
struct SplineFitOptions {
  // Layout, degree, elements per patch direction, the least-squares penalty λ (fit_inverse_map).
  FitOptions fit;
  // Knot lines of the seven-patch layout. Given: used as they are (no refinement). Otherwise
  // refined from the uniform ones (below).
  std::optional<CubedSphereKnots> knot_lines;
  // Error-driven knot lines (seven patches): while the least-squares fit has a boundary element
  // farther than `above` from the input surface, the spans under the elements within
  // mark_fraction of the largest error are halved (refine_far_boundary_elements), at most `rounds`
  // times, while the layout stays within budget_factor times the uniform layout's control points
  // and, when iga_levels > 0, within max_iga_functions functions on iga-check's finest level. A
  // round that does not lower the largest error by at least min_gain (a fraction of it) is dropped
  // and ends the refinement: the error there is not one that finer knot lines resolve (0: every
  // round is kept).
  struct Refinement {
    double above = 0.015;  // 0: keep the uniform knots
    int rounds = 6;
    double min_gain = 0.1;
    double mark_fraction = 0.8;
    int budget_factor = 4;
    int iga_levels = 0;
    double max_iga_functions = 2e6;
  } refinement;
  // Local smoothing: where the least-squares fit folds (det J <= 0) at more than `above` of the
  // check points of spline_quality (a folded region, not isolated folds), the penalty on the
  // elements with such points is raised `factor` times, graded so that neighbouring elements of a
  // patch (26-neighbourhood) differ at most `grade` times, and the fit redone, at most `rounds`
  // times and while the folds become fewer; the untangling takes the rest. Each round moves the
  // boundary there off the input surface, which the surface pass brings back. 0 rounds: none.
  struct LocalSmoothing {
    double above = 1e-3;
    int rounds = 6;
    double factor = 10;
    double grade = 2;
  } local_smoothing;
  // Attempts: where folds survive the untangling, the fit is redone with a √10× stronger penalty,
  // at most `count` attempts in all (λ up to 100× at 5); the attempt with the fewest folds is kept.
  // If folds survive every attempt on refined knot lines, the uniform layout is tried the same way.
  int attempts = 5;
  // Quality pass on a valid fit where the volume ratio to the layout falls to improve_below of
  // its mean or the scaled Jacobian to improve_scaled_below (improve_spline); 0 and 0: none. The
  // surface pass keeps improve_scaled_below as its floor on the scaled Jacobian.
  double improve_below = 0.05;
  double improve_scaled_below = 0.05;
  // Surface pass on a valid fit where its boundary is farther than surface_above from the input
  // surface, then regional passes where it stays above refinement.above
  // (fit_boundary_to_surface); 0: none. By default the refinement's bound: the knot lines bring the
  // least-squares fit within it, the pass the spots they did not; a smaller value pulls the whole
  // boundary closer, at a cost that grows with the boundary it frees.
  double surface_above = 0.015;
  // The verdict on boundary fidelity: the final spline's boundary may be at most this far from the
  // input surface (spline_boundary_error's max); 0: not judged.
  double max_boundary_error = 0.02;
};

// What fit_spline did and reached.
struct SplineFitResult {
  Multipatch spline;           // the fitted volume, ball layout → solid
  Multipatch layout;           // the ball layout it was fitted on (the same knots)
  CubedSphereKnots knots;      // its knot lines (seven patches)
  std::vector<double> refinement_max_errors;  // boundary max error (relative) before each refinement
  bool refinement_dropped = false;  // the uniform layout was kept after refining
  double smoothing = 0;             // λ of the kept attempt
  std::vector<double> smoothing_tried;
  int local_smoothing_rounds = 0;   // rounds of local smoothing kept on the kept attempt
  FitStats stats;                   // of the kept attempt's least squares
  SplineQuality quality;            // of the final spline
  // Untangling of the kept attempt (if it had folds): the result and the folded check points before.
  std::optional<SplineUntangleResult> untangle;
  long untangle_points_before = 0, untangle_points_after = 0;
  std::optional<CertificateRepairResult> certificate_repair;  // if the certificate found folds
  std::optional<SplineImproveResult> improve;                  // if the quality pass freed points
  std::optional<SplineSurfaceFitResult> surface;               // if the surface pass freed points
  double surface_volume_error_before = 0, surface_min_scaled_before = 0;  // before the surface pass
  BoundaryError boundary;  // of the final spline against the input surface
  bool valid = false;      // det J > 0 at every check point and proved on every element
  bool boundary_within = false;  // boundary.max_rel <= max_boundary_error (always, where that is 0)
  // Wall seconds per step, over all attempts: the refinement's least-squares fits and boundary
  // errors; the attempts' least-squares fits; their quality checks, untangling and certificate
  // repair; the quality pass; the surface pass; the final boundary error.
  struct PhaseSeconds {
    double refinement = 0, least_squares = 0, untangling = 0, quality = 0, surface = 0, boundary = 0;
  } phase_seconds;
  double seconds = 0;
};

// Fits the inverse of a ball map. ball: the ball mesh (#V by 3 points in the unit ball, its
// boundary on the sphere, tets #T by 4); source: #V by 3 positions of its vertices in the solid.
// log (optional) receives one line per step, without a trailing newline.
// Throws std::invalid_argument on attempts < 1, on a local smoothing factor or grade < 1, on
// knot_lines with another layout than seven patches or that cubed_sphere_ball rejects, and what
// fit_inverse_map throws.
SplineFitResult fit_spline(const TetMesh& ball, const RowMatrixX3d& source, const SplineFitOptions& options = {},
                           const std::function<void(const std::string&)>& log = {});

}  // namespace ballmap
