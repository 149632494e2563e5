// SPDX-License-Identifier: GPL-3.0-or-later
// Quality of a fitted spline volume: det J and scaled Jacobian at Gauss points and at the det J
// interpolation nodes, its certificate, its volume against the solid's, and its volume distortion.
#pragma once

#include "ballmap/fit/jacobian_certificate.h"
#include "ballmap/fit/jacobian_stats.h"

namespace ballmap {

struct SplineQuality {
  JacobianStats gauss;  // at the Gauss points (volume: ∫det J)
  JacobianStats nodes;  // at the det J interpolation nodes (node_jacobian_stats)
  JacobianCertificate certificate;  // det J > 0 proved element by element, or not (certify_jacobian)
  double volume_error_rel = 0;  // (∫det J - reference volume) / reference volume
  // Coefficient of variation (std / mean) of r = det J_fit / det J_ball over the ball's volume
  // measure det J_ball dξ at the Gauss points where det J_ball > 0: 0 iff the fit composed with the
  // inverse ball layout preserves volume up to a constant factor.
  double det_ratio_cv = 0;
  // The points of both grids with det J <= 0, or if there are none the elements the certificate
  // proves negative between them: 0 iff the fit is valid as far as both can tell (uncertain
  // elements aside).
  long folds() const {
    const long points = gauss.nonpositive + nodes.nonpositive;
    return points > 0 ? points : certificate.negative;
  }
};

// fit and ball: multipatches on the same bases (a fit and its ball layout, e.g. fit_inverse_map and
// ball_layout with the same options). gauss: points per element direction (0: 3p/2 + 1, exact
// volume); node_intervals: jacobian_nodes's (0: 3p - 1, the nodes that determine det J).
SplineQuality spline_quality(const Multipatch& fit, const Multipatch& ball, double reference_volume, int gauss = 0,
                             int node_intervals = 0);

}  // namespace ballmap
