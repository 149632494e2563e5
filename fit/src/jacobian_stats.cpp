// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/fit/jacobian_stats.h"

#include <algorithm>
#include <limits>

#include <Eigen/LU>

#include "ballmap/fit/gauss_legendre.h"

namespace ballmap {

JacobianStats gauss_jacobian_stats(const Multipatch& mp, int n) {
  JacobianStats s;
  s.min_det = std::numeric_limits<double>::infinity();
  s.max_det = -std::numeric_limits<double>::infinity();
  for (const TensorVolume& V : mp.patches)
    for_each_gauss_point(V, n, [&](const Eigen::Vector3d& uvw, double w) {
      const double det = V.jacobian(uvw).determinant();
      s.volume += w * det;
      s.min_det = std::min(s.min_det, det);
      s.max_det = std::max(s.max_det, det);
      ++s.points;
      if (det <= 0) ++s.nonpositive;
    });
  return s;
}

}  // namespace ballmap
