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
  const int stride = std::max({pu, pv, pw}) + 1;
  double* buffer = stack.data();
  if (stride > kStack) heap.resize(6 * stride), buffer = heap.data();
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

void TensorVolume::for_each_grid_jacobian(const std::array<std::vector<double>, 3>& grid,
                                          const std::function<void(int, int, int, const Eigen::Matrix3d&)>& f) const {
  // Per direction and node: the first function nonzero there and the p+1 values and slopes.
  std::array<std::vector<int>, 3> first;
  std::array<Eigen::MatrixXd, 3> N, dN;  // p+1 by nodes
  for (int d = 0; d < 3; ++d) {
    const int p = bases[d].degree(), m = static_cast<int>(grid[d].size());
    first[d].resize(m);
    N[d].resize(p + 1, m);
    dN[d].resize(p + 1, m);
    for (int q = 0; q < m; ++q) {
      const int span = bases[d].span(grid[d][q]);
      first[d][q] = span - p;
      bases[d].values_and_slopes(span, grid[d][q], N[d].col(q).data(), dN[d].col(q).data());
    }
  }
  const int nu = static_cast<int>(grid[0].size()), nv = static_cast<int>(grid[1].size()), nw = static_cast<int>(grid[2].size());
  const int cv = count(1), cw = count(2);
  const int m0 = bases[0].degree() + 1, m1 = bases[1].degree() + 1, m2 = bases[2].degree() + 1;
  using Vectors = std::vector<Eigen::Vector3d>;
  // S·(i, b, c) = Σ_a (N, N')_a(u_i) P_abc over every control row (b, c).
  Vectors S0(static_cast<size_t>(nu) * cv * cw), S1(S0.size());
  for (int c = 0; c < cw; ++c)
    for (int b = 0; b < cv; ++b)
      for (int i = 0; i < nu; ++i) {
        Eigen::Vector3d s0 = Eigen::Vector3d::Zero(), s1 = Eigen::Vector3d::Zero();
        for (int a = 0; a < m0; ++a) {
          const Eigen::Vector3d P = control.row(index(first[0][i] + a, b, c)).transpose();
          s0 += N[0](a, i) * P, s1 += dN[0](a, i) * P;
        }
        const size_t r = i + static_cast<size_t>(nu) * (b + static_cast<size_t>(cv) * c);
        S0[r] = s0, S1[r] = s1;
      }
  // T··(i, j, c) = Σ_b: T00 = N N P, T01 = N N' P (v derivative), T10 = N' N P (u derivative).
  Vectors T00(static_cast<size_t>(nu) * nv * cw), T01(T00.size()), T10(T00.size());
  for (int c = 0; c < cw; ++c)
    for (int j = 0; j < nv; ++j)
      for (int i = 0; i < nu; ++i) {
        Eigen::Vector3d t00 = Eigen::Vector3d::Zero(), t01 = t00, t10 = t00;
        for (int b = 0; b < m1; ++b) {
          const size_t r = i + static_cast<size_t>(nu) * (first[1][j] + b + static_cast<size_t>(cv) * c);
          t00 += N[1](b, j) * S0[r], t01 += dN[1](b, j) * S0[r], t10 += N[1](b, j) * S1[r];
        }
        const size_t r = i + static_cast<size_t>(nu) * (j + static_cast<size_t>(nv) * c);
        T00[r] = t00, T01[r] = t01, T10[r] = t10;
      }
  for (int k = 0; k < nw; ++k)
    for (int j = 0; j < nv; ++j)
      for (int i = 0; i < nu; ++i) {
        Eigen::Matrix3d J = Eigen::Matrix3d::Zero();
        for (int c = 0; c < m2; ++c) {
          const size_t r = i + static_cast<size_t>(nu) * (j + static_cast<size_t>(nv) * (first[2][k] + c));
          J.col(0) += N[2](c, k) * T10[r], J.col(1) += N[2](c, k) * T01[r], J.col(2) += dN[2](c, k) * T00[r];
        }
        f(i, j, k, J);
      }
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
