// SPDX-License-Identifier: GPL-3.0-or-later
// Quality of a fitted spline volume: det J and scaled Jacobian at Gauss points and on a dense
// uniform sample, its volume against the solid's, and how far it is from volume preserving.
#pragma once

#include "ballmap/fit/jacobian_stats.h"

namespace ballmap {

struct SplineQuality {
  JacobianStats gauss;    // at the Gauss points (volume: ∫det J)
  JacobianStats uniform;  // on the uniform sample
  double volume_error_rel = 0;  // (∫det J - reference volume) / reference volume
  // Coefficient of variation (std / mean) of r = det J_fit / det J_ball over the ball's volume
  // measure det J_ball dξ at the Gauss points where det J_ball > 0: 0 iff the fit composed with the
  // inverse ball layout preserves volume up to a constant factor.
  double det_ratio_cv = 0;
};

// fit and ball: multipatches on the same bases (a fit and its ball layout, e.g. fit_inverse_map and
// ball_layout with the same options). gauss: points per element direction (0: 3p/2 + 1, exact
// volume); uniform: points per patch direction (0: 8 per element + 1).
SplineQuality spline_quality(const Multipatch& fit, const Multipatch& ball, double reference_volume, int gauss = 0,
                             int uniform = 0);

}  // namespace ballmap
