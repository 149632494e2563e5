// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/core/tensor_volume.h"

#include <algorithm>
#include <array>
#include <stdexcept>
#include <string>
#include <vector>

namespace ballmap {

TensorVolume::TensorVolume(std::array<BSplineBasis, 3> b, Eigen::Matrix<double, Eigen::Dynamic, 3> c)
    : bases(std::move(b)), control(std::move(c)) {
  const long n = static_cast<long>(count(0)) * count(1) * count(2);
  if (control.rows() != n)
    throw std::invalid_argument("tensor volume: " + std::to_string(control.rows()) + " control points, the bases need " +
                                std::to_string(n));
}

Eigen::Vector3d TensorVolume::point(const Eigen::Vector3d& uvw) const {
  Eigen::Vector3d x;
  jacobian(uvw, &x);
  return x;
}

Eigen::Matrix3d TensorVolume::jacobian(const Eigen::Vector3d& uvw, Eigen::Vector3d* point) const {
  std::array<int, 3> span;
  const int pu = bases[0].degree(), pv = bases[1].degree(), pw = bases[2].degree();
  constexpr int kStack = 16;
  std::array<double, 6 * kStack> stack;
  std::vector<double> heap;
  double* buffer = stack.data();
  if (std::max({pu, pv, pw}) + 1 > kStack) heap.resize(6 * (std::max({pu, pv, pw}) + 1)), buffer = heap.data();
  const int stride = std::max({pu, pv, pw}) + 1;
  std::array<double*, 3> N, dN;  // values and first derivatives of the p_d+1 functions nonzero there
  for (int d = 0; d < 3; ++d) {
    span[d] = bases[d].span(uvw(d));
    N[d] = buffer + 2 * d * stride, dN[d] = N[d] + stride;
    bases[d].values_and_slopes(span[d], uvw(d), N[d], dN[d]);
  }
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
  Eigen::Matrix3d J = Eigen::Matrix3d::Zero();
  for (int c = 0; c <= pw; ++c)
    for (int b = 0; b <= pv; ++b)
      for (int a = 0; a <= pu; ++a) {
        const Eigen::Vector3d P =
            control.row(index(span[0] - pu + a, span[1] - pv + b, span[2] - pw + c)).transpose();
        const double nu = N[0][a], nv = N[1][b], nw = N[2][c];
        x += nu * nv * nw * P;
        J.col(0) += dN[0][a] * nv * nw * P;
        J.col(1) += nu * dN[1][b] * nw * P;
        J.col(2) += nu * nv * dN[2][c] * P;
      }
  if (point) *point = x;
  return J;
}

void TensorVolume::insert_knot(int direction, double t) {
  if (direction < 0 || direction > 2) throw std::invalid_argument("tensor volume: direction " + std::to_string(direction));
  // Lay the control net out as count(direction) rows of all lines' coordinates, insert, put back.
  const std::array<int, 3> n{count(0), count(1), count(2)};
  const int d1 = (direction + 1) % 3, d2 = (direction + 2) % 3;
  Eigen::MatrixXd lines(n[direction], 3 * n[d1] * n[d2]);
  std::array<int, 3> ijk;
  for (ijk[direction] = 0; ijk[direction] < n[direction]; ++ijk[direction])
    for (ijk[d2] = 0; ijk[d2] < n[d2]; ++ijk[d2])
      for (ijk[d1] = 0; ijk[d1] < n[d1]; ++ijk[d1])
        lines.block<1, 3>(ijk[direction], 3 * (ijk[d1] + n[d1] * ijk[d2])) = control.row(index(ijk[0], ijk[1], ijk[2]));
  const Eigen::MatrixXd refined = bases[direction].insert_knot(t, lines);
  control.resize(static_cast<long>(count(0)) * count(1) * count(2), 3);
  for (ijk[direction] = 0; ijk[direction] < count(direction); ++ijk[direction])
    for (ijk[d2] = 0; ijk[d2] < n[d2]; ++ijk[d2])
      for (ijk[d1] = 0; ijk[d1] < n[d1]; ++ijk[d1])
        control.row(index(ijk[0], ijk[1], ijk[2])) = refined.block<1, 3>(ijk[direction], 3 * (ijk[d1] + n[d1] * ijk[d2]));
}

void TensorVolume::refine_uniform(int direction) {
  const std::vector<double> b = bases[direction].breakpoints();
  for (size_t e = 0; e + 1 < b.size(); ++e) insert_knot(direction, 0.5 * (b[e] + b[e + 1]));
}

void TensorVolume::refine_uniform() {
  for (int d = 0; d < 3; ++d) refine_uniform(d);
}

}  // namespace ballmap
