// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/flipfix/detection.h"

#include <numbers>
#include <stdexcept>
#include <string>

#include "ballmap/core/geometry.h"
#include "ballmap/core/orientation.h"

namespace ballmap {

namespace {

Eigen::Vector3d corner(const RowMatrixX3d& X, const RowMatrixX4i& T, int t, int i) {
  return X.row(T(t, i)).transpose();
}

}  // namespace

Eigen::VectorXd target_volumes(const TetMesh& source) {
  Eigen::VectorXd volume = tet_volumes(source);
  for (int t = 0; t < volume.size(); ++t)
    if (!(volume[t] > 0))
      throw std::invalid_argument("repair_flips: source tet " + std::to_string(t) +
                                  " has non-positive volume " + std::to_string(volume[t]));
  return volume * ((4.0 * std::numbers::pi / 3.0) / volume.sum());
}

Eigen::VectorXd det_floors(const RowMatrixX4i& T, const std::vector<char>& on_sphere, double delta) {
  Eigen::VectorXd floor(T.rows());
  for (int t = 0; t < T.rows(); ++t)
    floor[t] = on_sphere[T(t, 0)] && on_sphere[T(t, 1)] && on_sphere[T(t, 2)] && on_sphere[T(t, 3)] ? 0.0 : delta;
  return floor;
}

std::vector<int> bad_tets(const RowMatrixX4i& T, const RowMatrixX3d& ball, const Eigen::VectorXd& target,
                          const Eigen::VectorXd& floor) {
  std::vector<int> bad;
  for (int t = 0; t < T.rows(); ++t)
    if (signed_volume(corner(ball, T, t, 0), corner(ball, T, t, 1), corner(ball, T, t, 2), corner(ball, T, t, 3)) <=
        floor[t] * target[t])
      bad.push_back(t);
  return bad;
}

}  // namespace ballmap
