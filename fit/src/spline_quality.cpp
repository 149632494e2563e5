// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/fit/spline_quality.h"

#include <cmath>
#include <stdexcept>
#include <vector>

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
  for (size_t k = 0; k < fit.patches.size(); ++k) {
    std::vector<double> det_ball;  // at the Gauss points, in for_each_gauss_jacobian's order
    for_each_gauss_jacobian(ball.patches[k], gauss, [&](const Eigen::Vector3d&, const Eigen::Matrix3d& J, double) {
      det_ball.push_back(J.determinant());
    });
    size_t g = 0;
    for_each_gauss_jacobian(fit.patches[k], gauss, [&](const Eigen::Vector3d&, const Eigen::Matrix3d& J, double w) {
      const double b = det_ball[g++];
      if (b <= 0) return;
      const double r = J.determinant() / b;
      mass += w * b;
      first += w * b * r;
      second += w * b * r * r;
    });
  }
  const double mean = first / mass;
  q.det_ratio_cv = std::sqrt(std::max(0.0, second / mass - mean * mean)) / std::abs(mean);
  return q;
}

}  // namespace ballmap
