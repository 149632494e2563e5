// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/core/distortion.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "ballmap/core/geometry.h"
#include "ballmap/core/orientation.h"

namespace ballmap {

namespace {

// The p-quantile of sorted values, interpolating linearly between order statistics at
// position p·(n-1) (numpy's default "linear" method). Precondition: !sorted.empty().
double quantile_of_sorted(const std::vector<double>& sorted, double p) {
  const double pos = p * static_cast<double>(sorted.size() - 1);
  const size_t below = static_cast<size_t>(std::floor(pos));
  const size_t above = std::min(below + 1, sorted.size() - 1);
  const double frac = pos - static_cast<double>(below);
  return sorted[below] + frac * (sorted[above] - sorted[below]);
}

struct TetCorners {
  Eigen::Vector3d p[4];
};

TetCorners corners(const RowMatrixX3d& V, const RowMatrixX4i& T, int t) {
  TetCorners c;
  for (int k = 0; k < 4; ++k) c.p[k] = V.row(T(t, k)).transpose();
  return c;
}

}  // namespace

DistributionStats describe(std::vector<double> values) {
  DistributionStats s;
  if (values.empty()) return s;
  std::sort(values.begin(), values.end());
  s.count = static_cast<long>(values.size());
  // Summing deviations from the median keeps the rounding error of the mean at the scale of
  // the spread, not of the values (equal values give their value exactly).
  const double median = values[values.size() / 2];
  double deviations = 0;
  for (double v : values) deviations += v - median;
  s.mean = median + deviations / static_cast<double>(s.count);
  double squares = 0;
  for (double v : values) squares += (v - s.mean) * (v - s.mean);
  s.std = std::sqrt(squares / static_cast<double>(s.count));  // population standard deviation
  s.min = values.front();
  s.max = values.back();
  s.p5 = quantile_of_sorted(values, 0.05);
  s.p50 = quantile_of_sorted(values, 0.50);
  s.p95 = quantile_of_sorted(values, 0.95);
  return s;
}

Eigen::VectorXd log_volume_ratios(const TetMesh& source, const Eigen::VectorXd& source_volumes,
                                  const RowMatrixX3d& image) {
  Eigen::VectorXd ratio(source.num_tets());
  for (int t = 0; t < source.num_tets(); ++t) {
    const TetCorners f = corners(image, source.T, t);
    const bool positive = source_volumes[t] > 0 && orient3d(f.p[0], f.p[1], f.p[2], f.p[3]) > 0;
    ratio[t] = positive ? std::log(signed_volume(f.p[0], f.p[1], f.p[2], f.p[3]) / source_volumes[t])
                        : std::numeric_limits<double>::quiet_NaN();
  }
  return ratio;
}

MapDistortion map_distortion(const TetMesh& source, const RowMatrixX3d& image) {
  if (image.rows() != source.V.rows())
    throw std::invalid_argument("map_distortion: the image has " + std::to_string(image.rows()) +
                                " vertices, the source " + std::to_string(source.V.rows()));
  const int m = source.num_tets();
  const Eigen::VectorXd source_volumes = tet_volumes(source);
  for (int t = 0; t < m; ++t)
    if (!(source_volumes[t] > 0))
      throw std::invalid_argument("map_distortion: source tet " + std::to_string(t) +
                                  " has non-positive volume " + std::to_string(source_volumes[t]));
  MapDistortion d;
  // §5.4: the log of the ratio of the image's volume to the source's, per tet (NaN: inverted) ...
  d.log_volume_ratio = log_volume_ratios(source, source_volumes, image);
  d.inverted.assign(m, 0);
  d.log_angle_ratio.reserve(6 * static_cast<size_t>(m));
  std::vector<double> log_volumes;
  log_volumes.reserve(m);
  for (int t = 0; t < m; ++t) {
    if (std::isnan(d.log_volume_ratio[t])) {
      d.inverted[t] = 1;
      ++d.inverted_tets;
      continue;
    }
    log_volumes.push_back(d.log_volume_ratio[t]);
    const TetCorners s = corners(source.V, source.T, t), f = corners(image, source.T, t);
    // ... and of the image's dihedral angle to the source's, per tet edge.
    const auto source_angles = tet_dihedral_angles(s.p[0], s.p[1], s.p[2], s.p[3]);
    const auto image_angles = tet_dihedral_angles(f.p[0], f.p[1], f.p[2], f.p[3]);
    for (int e = 0; e < 6; ++e) d.log_angle_ratio.push_back(std::log(image_angles[e] / source_angles[e]));
  }
  d.volume = describe(std::move(log_volumes));
  d.angle = describe(d.log_angle_ratio);
  return d;
}

}  // namespace ballmap
