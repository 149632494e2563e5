// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/flipfix/untangling_energy.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace ballmap {

Eigen::Vector3d UntanglingEnergy::position(const double* x, int local) const {
  if (local < region_.num_free) return Eigen::Vector3d(x[3 * local], x[3 * local + 1], x[3 * local + 2]);
  return region_.fixed.row(local - region_.num_free).transpose();
}

namespace {

// Regions of fewer tets are evaluated on one thread (the tasks would cost more than they save).
constexpr std::size_t kParallelTets = 4096;

// f(i) for i in [0, n), in parallel when the region has at least kParallelTets tets.
template <class F>
void for_each_index(std::size_t n, std::size_t num_tets, F&& f) {
  if (num_tets < kParallelTets) {
    for (std::size_t i = 0; i < n; ++i) f(i);
    return;
  }
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 512), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) f(i);
  });
}

}  // namespace

UntanglingEnergy::UntanglingEnergy(const RegionGeometry& region, double theta, double eps)
    : region_(region), theta_(theta), eps_(eps), corner_offset_(region.num_free + 1, 0) {
  for (const auto& tet : region.tets)
    for (int v : tet)
      if (v < region.num_free) ++corner_offset_[v + 1];
  for (int j = 0; j < region.num_free; ++j) corner_offset_[j + 1] += corner_offset_[j];
  corner_.resize(corner_offset_.back());
  std::vector<int> next(corner_offset_.begin(), corner_offset_.end() - 1);
  for (std::size_t t = 0; t < region.tets.size(); ++t)
    for (int i = 0; i < 4; ++i)
      if (region.tets[t][i] < region.num_free) corner_[next[region.tets[t][i]]++] = static_cast<int>(4 * t) + i;
}

// Each tet's energy and dE/dX are computed on their own (in parallel), then the energies are summed
// in tet order and each free vertex sums its corners' gradients in tet order: the result is the
// same bits on any number of threads.
double UntanglingEnergy::evaluate(const double* x, double* gradient) const {
  work_ += static_cast<long>(region_.tets.size() + region_.faces.size());
  const std::size_t num_tets = region_.tets.size();
  tet_value_.resize(num_tets);
  if (gradient) tet_gradient_.resize(num_tets);
  for_each_index(num_tets, num_tets, [&](std::size_t t) {
    const auto& tet = region_.tets[t];
    const Eigen::Matrix<double, 4, 3>& G = region_.jacobian_operator[t];
    Eigen::Matrix<double, 3, 4> X;
    for (int i = 0; i < 4; ++i) X.col(i) = position(x, tet[i]);
    Eigen::Matrix3d dJ;
    tet_value_[t] = foldover_free_energy(X * G, theta_, eps_, region_.target_volume[t], gradient ? &dJ : nullptr);
    if (gradient) tet_gradient_[t] = dJ * G.transpose();  // J = X G, so dE/dX = dE/dJ Gᵀ
  });
  double energy = 0;
  for (std::size_t t = 0; t < num_tets; ++t) energy += tet_value_[t];
  if (gradient)
    for_each_index(static_cast<std::size_t>(region_.num_free), num_tets, [&](std::size_t j) {
      Eigen::Vector3d g = Eigen::Vector3d::Zero();
      for (int k = corner_offset_[j]; k < corner_offset_[j + 1]; ++k) g += tet_gradient_[corner_[k] / 4].col(corner_[k] % 4);
      for (int k = 0; k < 3; ++k) gradient[3 * j + k] = g[k];
    });
  for (const auto& face : region_.faces) {
    const Eigen::Vector3d a = position(x, face[0]), b = position(x, face[1]), c3 = position(x, face[2]);
    const double d = a.dot(b.cross(c3)) / region_.face_det_scale;
    const double c = chi(d, eps_), g = (d * d + 1) / c;
    const double w = theta_ * region_.face_weight;
    energy += w * g;
    if (!gradient) continue;
    const double dg = w * (2 * d - g * chi_derivative(d, eps_)) / c / region_.face_det_scale;
    const Eigen::Vector3d grad[3] = {b.cross(c3), c3.cross(a), a.cross(b)};  // d det(a, b, c) / d(a, b, c)
    for (int i = 0; i < 3; ++i)
      if (face[i] < region_.num_free)
        for (int k = 0; k < 3; ++k) gradient[3 * face[i] + k] += dg * grad[i][k];
  }
  return energy;
}

UntanglingEnergy::MinDet UntanglingEnergy::min_det(const double* x) const {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  MinDet m{kInf, kInf, kInf};
  work_ += static_cast<long>(region_.tets.size() + region_.faces.size());
  const std::size_t num_tets = region_.tets.size();
  tet_value_.resize(num_tets);  // each tet's det J
  for_each_index(num_tets, num_tets, [&](std::size_t t) {
    Eigen::Matrix<double, 3, 4> X;
    for (int i = 0; i < 4; ++i) X.col(i) = position(x, region_.tets[t][i]);
    tet_value_[t] = (X * region_.jacobian_operator[t]).determinant();
  });
  for (std::size_t t = 0; t < num_tets; ++t) {
    m.tet = std::min(m.tet, tet_value_[t]);
    m.margin = std::min(m.margin, tet_value_[t] - region_.det_floor[t]);
  }
  for (const auto& face : region_.faces)
    m.face = std::min(m.face, position(x, face[0]).dot(position(x, face[1]).cross(position(x, face[2]))) /
                                  region_.face_det_scale);
  return m;
}

}  // namespace ballmap
