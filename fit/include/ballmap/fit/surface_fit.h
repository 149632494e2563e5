// SPDX-License-Identifier: GPL-3.0-or-later
// Boundary fidelity of a valid fitted spline volume: its boundary pulled onto the input surface
// (closest points, re-set before every solve) under untangle_spline's barrier, so it stays valid.
#pragma once

#include <string>
#include <vector>

#include "ballmap/core/tet_mesh.h"
#include "ballmap/core/multipatch.h"
#include "ballmap/fit/spline_quality.h"
#include "ballmap/fit/spline_untangle.h"

namespace ballmap {

// Work limit of fit_boundary_to_surface (untangle_spline's unit).
inline constexpr long kSurfaceWork = 4'000'000'000;

// The state of a surface pass that was written back: none, the latest valid state, or the valid
// state with the smallest boundary max (the fallback where the latest raises it).
enum class SurfaceState { none, latest, smallest_max };

// Why a state of a surface pass was not written back, with the figures that decided it: the max in
// the pass's region or the whole boundary's max would not fall, its rms would rise (before ->
// after, relative to the diagonal), det J <= 0 at `count` check points, or the certificate proves
// `count` elements negative.
struct SurfaceRejection {
  enum class Reason { region_max_not_falling, max_not_falling, rms_rising, folded_points, negative_elements };
  SurfaceState state = SurfaceState::latest;
  Reason reason = Reason::max_not_falling;
  double before = 0, after = 0;  // the figures compared (the first three reasons)
  long count = 0;                // points or elements (the last two)
};

// "latest", "smallest max", "none".
const char* to_string(SurfaceState state);
// One line, e.g. "latest: the boundary max would not fall (0.012 -> 0.013)"; a list: the lines
// joined by "; ".
std::string to_string(const SurfaceRejection& rejection);
std::string to_string(const std::vector<SurfaceRejection>& rejections);

// One regional pass of fit_boundary_to_surface.
struct RegionalPass {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  // the worst boundary point it started from
  double region_max_before = 0, region_max_after = 0;  // over its samples in the energy, relative
  double max_after = 0, rms_after = 0;  // the whole boundary's, of the state written back, else the last tried
  int free_control_points = 0, solves = 0;
  double seconds = 0;
  SurfaceState kept_state = SurfaceState::none;  // the state written back
  std::vector<SurfaceRejection> rejected;        // why no state was written back (each state tried, in order)
  int extra_points = 0;  // points between the check points an earlier try at this region folded, in its check grid
};

struct SplineSurfaceFitResult {
  bool improved = false;
  SurfaceState kept_state = SurfaceState::none;  // the state written back
  double max_before = 0, max_after = 0, rms_before = 0, rms_after = 0;  // spline_boundary_error's, relative (after: of the state written back, else the last tried)
  int free_control_points = 0;
  long samples = 0;        // boundary samples in the energy
  long active_points = 0;  // check points in the energy at the end
  int solves = 0;   // over all passes
  int regions = 0;  // regional passes kept
  std::vector<RegionalPass> passes;  // every regional pass tried, in order
  double region_max_before = 0, region_max_after = 0;  // a single regional pass's (see RegionalPass)
  std::vector<SurfaceRejection> rejected;  // why no state was written back (each state tried, in order); empty if one was
  int repair_rounds = 0;  // untangle_between_nodes rounds on the states tried
  long work = 0;
  double seconds = 0;
};

// If fit is valid (det J > 0 at every check point of untangle_spline's defaults), the control
// points whose functions are nonzero within one element of a boundary element with a sample
// farther than `above` (relative to the bounding-box diagonal of V) from the surface F (#F by 3
// rows of V), the boundary ones too and untied, minimize
//   E = E_0 + Σ_s w_s ((n_s·r_s)² + 0.1 |r_s|²),  r_s = x(ξ_s) - c_s,
// E_0 untangle_spline's barrier (ε = 0: +∞ unless every D of the energy > 0) over the Gauss points
// of their elements and an active set of check points (those with D <= 0.05 and the nodes on the
// sphere); ξ_s the samples of spline_boundary_error on which a free function is nonzero,
// c_s the closest surface point of x(ξ_s) and n_s the normal of its triangle, re-set before every
// L-BFGS solve (iterative closest points: point to plane lets the boundary slide along the
// surface, the point-to-point share keeps it from drifting where the surface is flat); w_s =
// kSurfaceWeight (10) times untangle_spline's anchor weight times the sample's share of the sphere
// (trapezoidal rule) over a boundary element's: a boundary element h/10 off the surface (h =
// cbrt(V_fit / elements)) costs about ten undistorted elements. E_0 keeps the fit valid, and where
// the boundary moves its volume ratio to the ball layout near constant.
// After each solve both check grids are evaluated; if some check point folded, the new low points
// join the energy and the step from the last valid state is halved (at most 3 times) until none
// folds and E fell, else it is undone. It ends after 20 solves, when a solve lowers E by less than
// 10⁻⁴ relatively and no point joins, or at work_limit. The latest valid state is written back if
// spline_boundary_error's max falls and its rms does not rise (checked first), spline_quality
// finds det J > 0 at every point and its certificate no more negative elements than the fit's
// (where it finds more, untangle_between_nodes first removes what it can, and the boundary is
// checked again), else on the same terms the valid state a solve started from with the smallest
// max (a pull onto the surface can lower the rms and raise the max); quality is then its. A folded fit, or one whose boundary is within `above`
// everywhere, is left untouched.
// Then, while the boundary max is above regions_above (relative; 0: never), at most 16 regional
// passes: the same over the samples within 7.5 % of the diagonal of the worst boundary point
// only, with a node grid of twice spline_quality's intervals per element, each kept if the max
// over its samples in the energy falls and the whole boundary's max and rms do not rise (else
// they end); at spline_quality's own node grid spots fold between the nodes under the pull.
// Where a regional pass
// is still not kept and the certificate found det J <= 0 between the check points of a state it
// tried, it runs again with those points (its negative_points) in the check grid, at most twice,
// so the barrier holds there too. Each pass has work_limit; each try is in `passes`, with the
// reason it was not kept. scaled_floor > 0 adds improve_spline's floor on the scaled Jacobian at
// that level to E_0, so the pull does not skew the elements it moves.
SplineSurfaceFitResult fit_boundary_to_surface(Multipatch& fit, const Multipatch& ball, const RowMatrixX3d& V,
                                               const RowMatrixX3i& F, double reference_volume, SplineQuality& quality,
                                               double above, double regions_above = 0, long work_limit = kSurfaceWork,
                                               double scaled_floor = 0);

}  // namespace ballmap
