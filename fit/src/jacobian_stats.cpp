// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/fit/jacobian_stats.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <Eigen/LU>

#include "ballmap/fit/gauss_legendre.h"

namespace ballmap {

namespace {

// Accumulates det J and the scaled Jacobian of weighted points, the latter also in a histogram of
// kBins bins over [-1, 1] for its percentile.
class JacobianAccumulator {
 public:
  static constexpr int kBins = 1 << 14;
  JacobianAccumulator() : histogram_(kBins, 0.0) {
    s_.min_det = s_.min_scaled = std::numeric_limits<double>::infinity();
    s_.max_det = -std::numeric_limits<double>::infinity();
  }
  void add(const PatchPoint& at, const Eigen::Matrix3d& J, double weight) {
    const double det = J.determinant();
    const double scaled = scaled_jacobian(J);
    s_.volume += weight * det;
    s_.min_det = std::min(s_.min_det, det);
    s_.max_det = std::max(s_.max_det, det);
    if (scaled < s_.min_scaled) s_.min_scaled = scaled, s_.min_scaled_at = at;
    scaled_sum_ += weight * scaled;
    weight_sum_ += weight;
    histogram_[std::clamp(static_cast<int>((scaled + 1) / 2 * kBins), 0, kBins - 1)] += weight;
    ++s_.points;
    if (det <= 0) ++s_.nonpositive;
  }
  JacobianStats result() const {
    JacobianStats s = s_;
    s.mean_scaled = scaled_sum_ / weight_sum_;
    // The upper end of the bin in which the cumulative weight reaches 1 %.
    double below = 0;
    int bin = 0;
    while (bin < kBins - 1 && (below += histogram_[bin]) < 0.01 * weight_sum_) ++bin;
    s.p1_scaled = std::min(-1 + 2.0 * (bin + 1) / kBins, 1.0);
    return s;
  }

 private:
  JacobianStats s_;
  double scaled_sum_ = 0, weight_sum_ = 0;
  std::vector<double> histogram_;
};

}  // namespace

double scaled_jacobian(const Eigen::Matrix3d& J) {
  const double lengths = J.col(0).norm() * J.col(1).norm() * J.col(2).norm();
  return lengths > 0 ? J.determinant() / lengths : 0;
}

JacobianStats gauss_jacobian_stats(const Multipatch& mp, int n) {
  JacobianAccumulator acc;
  for (int p = 0; p < static_cast<int>(mp.patches.size()); ++p)
    for_each_gauss_jacobian(mp.patches[p], n, [&](const Eigen::Vector3d& uvw, const Eigen::Matrix3d& J, double w) {
      acc.add({p, uvw}, J, w);
    });
  return acc.result();
}

std::vector<double> jacobian_nodes(const BSplineBasis& basis, int intervals) {
  if (intervals < 0) throw std::invalid_argument("Jacobian nodes: " + std::to_string(intervals) + " intervals per element (need >= 0)");
  const int q = intervals > 0 ? intervals : 3 * basis.degree() - 1;
  const std::vector<double> b = basis.breakpoints();
  std::vector<double> t{b.front()};
  for (size_t e = 0; e + 1 < b.size(); ++e) {
    for (int i = 1; i < q; ++i) t.push_back(b[e] + (b[e + 1] - b[e]) * 0.5 * (1 - std::cos(M_PI * i / q)));
    t.push_back(b[e + 1]);
  }
  return t;
}

JacobianStats node_jacobian_stats(const Multipatch& mp, int intervals) {
  JacobianAccumulator acc;
  // The trapezoidal weights of the nodes of one direction.
  const auto trapezoid = [](const std::vector<double>& t) {
    std::vector<double> w(t.size());
    for (size_t i = 0; i < t.size(); ++i) w[i] = 0.5 * (t[std::min(i + 1, t.size() - 1)] - t[i > 0 ? i - 1 : 0]);
    return w;
  };
  for (int p = 0; p < static_cast<int>(mp.patches.size()); ++p) {
    const TensorVolume& V = mp.patches[p];
    std::array<std::vector<double>, 3> t, w;
    for (int d = 0; d < 3; ++d) t[d] = jacobian_nodes(V.bases[d], intervals), w[d] = trapezoid(t[d]);
    V.for_each_grid_jacobian(t, [&](int i, int j, int k, const Eigen::Matrix3d& J) {
      acc.add({p, {t[0][i], t[1][j], t[2][k]}}, J, w[0][i] * w[1][j] * w[2][k]);
    });
  }
  return acc.result();
}

}  // namespace ballmap
