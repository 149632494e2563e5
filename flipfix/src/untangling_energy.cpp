// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/flipfix/untangling_energy.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Geometry>
#include <Eigen/LU>

namespace ballmap {

Eigen::Vector3d UntanglingEnergy::position(const double* x, int local) const {
  if (local < region_.num_free) return Eigen::Vector3d(x[3 * local], x[3 * local + 1], x[3 * local + 2]);
  return region_.fixed.row(local - region_.num_free).transpose();
}

double UntanglingEnergy::evaluate(const double* x, double* gradient) const {
  if (gradient) std::fill(gradient, gradient + num_parameters(), 0.0);
  work_ += static_cast<long>(region_.tets.size() + region_.faces.size());
  double energy = 0;
  for (size_t t = 0; t < region_.tets.size(); ++t) {
    const auto& tet = region_.tets[t];
    const Eigen::Matrix<double, 4, 3>& G = region_.jacobian_operator[t];
    Eigen::Matrix<double, 3, 4> X;
    for (int i = 0; i < 4; ++i) X.col(i) = position(x, tet[i]);
    Eigen::Matrix3d dJ;
    energy += foldover_free_energy(X * G, theta_, eps_, region_.target_volume[t], gradient ? &dJ : nullptr);
    if (!gradient) continue;
    // J = X G, so dE/dX = dE/dJ Gᵀ.
    const Eigen::Matrix<double, 3, 4> dX = dJ * G.transpose();
    for (int i = 0; i < 4; ++i)
      if (tet[i] < region_.num_free)
        for (int k = 0; k < 3; ++k) gradient[3 * tet[i] + k] += dX(k, i);
  }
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
  for (size_t t = 0; t < region_.tets.size(); ++t) {
    Eigen::Matrix<double, 3, 4> X;
    for (int i = 0; i < 4; ++i) X.col(i) = position(x, region_.tets[t][i]);
    const double det = (X * region_.jacobian_operator[t]).determinant();
    m.tet = std::min(m.tet, det);
    m.margin = std::min(m.margin, det - region_.det_floor[t]);
  }
  for (const auto& face : region_.faces)
    m.face = std::min(m.face, position(x, face[0]).dot(position(x, face[1]).cross(position(x, face[2]))) /
                                  region_.face_det_scale);
  return m;
}

}  // namespace ballmap
