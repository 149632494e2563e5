// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/fit/jacobian_stats.h"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>

#include <Eigen/LU>

#include "ballmap/fit/gauss_legendre.h"

namespace ballmap {

namespace {

// Accumulates det J and the scaled Jacobian of weighted points.
class JacobianAccumulator {
 public:
  JacobianAccumulator() {
    s_.min_det = s_.min_scaled = std::numeric_limits<double>::infinity();
    s_.max_det = -std::numeric_limits<double>::infinity();
  }
  void add(const Eigen::Matrix3d& J, double weight) {
    const double det = J.determinant();
    const double lengths = J.col(0).norm() * J.col(1).norm() * J.col(2).norm();
    const double scaled = lengths > 0 ? det / lengths : 0;
    s_.volume += weight * det;
    s_.min_det = std::min(s_.min_det, det);
    s_.max_det = std::max(s_.max_det, det);
    s_.min_scaled = std::min(s_.min_scaled, scaled);
    scaled_sum_ += weight * scaled;
    weight_sum_ += weight;
    ++s_.points;
    if (det <= 0) ++s_.nonpositive;
  }
  JacobianStats result() const {
    JacobianStats s = s_;
    s.mean_scaled = scaled_sum_ / weight_sum_;
    return s;
  }

 private:
  JacobianStats s_;
  double scaled_sum_ = 0, weight_sum_ = 0;
};

}  // namespace

JacobianStats gauss_jacobian_stats(const Multipatch& mp, int n) {
  JacobianAccumulator acc;
  for (const TensorVolume& V : mp.patches)
    for_each_gauss_point(V, n, [&](const Eigen::Vector3d& uvw, double w) { acc.add(V.jacobian(uvw), w); });
  return acc.result();
}

std::vector<double> uniform_sample_parameters(const BSplineBasis& basis, int m) {
  if (m < 2) throw std::invalid_argument("uniform Jacobian sample: " + std::to_string(m) + " points per direction (need >= 2)");
  std::vector<double> t(m);
  for (int i = 0; i < m; ++i) t[i] = basis.lo() + (basis.hi() - basis.lo()) * i / (m - 1);
  return t;
}

JacobianStats uniform_jacobian_stats(const Multipatch& mp, int m) {
  JacobianAccumulator acc;
  for (const TensorVolume& V : mp.patches) {
    double parameter_volume = 1;
    for (const BSplineBasis& b : V.bases) parameter_volume *= b.hi() - b.lo();
    const double w = parameter_volume / (static_cast<double>(m) * m * m);
    const std::vector<double> u = uniform_sample_parameters(V.bases[0], m), v = uniform_sample_parameters(V.bases[1], m),
                              s = uniform_sample_parameters(V.bases[2], m);
    for (int k = 0; k < m; ++k)
      for (int j = 0; j < m; ++j)
        for (int i = 0; i < m; ++i) acc.add(V.jacobian(Eigen::Vector3d(u[i], v[j], s[k])), w);
  }
  return acc.result();
}

}  // namespace ballmap
