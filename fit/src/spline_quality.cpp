// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/fit/spline_quality.h"

#include <cmath>
#include <stdexcept>

#include <Eigen/LU>

#include "ballmap/fit/gauss_legendre.h"

namespace ballmap {

SplineQuality spline_quality(const Multipatch& fit, const Multipatch& ball, double reference_volume, int gauss, int node_intervals) {
  if (fit.patches.size() != ball.patches.size() || fit.patches.empty())
    throw std::invalid_argument("spline quality: the fit and the ball layout have different patch counts");
  const BSplineBasis& b0 = fit.patches[0].bases[0];
  if (gauss <= 0) gauss = (3 * b0.degree()) / 2 + 1;
  SplineQuality q;
  q.gauss = gauss_jacobian_stats(fit, gauss);
  q.nodes = node_jacobian_stats(fit, node_intervals);
  q.certificate = certify_jacobian(fit);
  q.volume_error_rel = (q.gauss.volume - reference_volume) / reference_volume;
  double mass = 0, first = 0, second = 0;  // Σ μ, Σ μ r, Σ μ r² with μ = w det J_ball
  for (size_t k = 0; k < fit.patches.size(); ++k)
    for_each_gauss_point(fit.patches[k], gauss, [&](const Eigen::Vector3d& uvw, double w) {
      const double det_ball = ball.patches[k].jacobian(uvw).determinant();
      if (det_ball <= 0) return;
      const double r = fit.patches[k].jacobian(uvw).determinant() / det_ball;
      mass += w * det_ball;
      first += w * det_ball * r;
      second += w * det_ball * r * r;
    });
  const double mean = first / mass;
  q.det_ratio_cv = std::sqrt(std::max(0.0, second / mass - mean * mean)) / std::abs(mean);
  return q;
}

}  // namespace ballmap
