// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/flipfix/untangling_energy.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Geometry>
#include <Eigen/LU>

namespace ballmap {

double chi(double D, double eps) {
  const double s = std::sqrt(eps * eps + D * D);
  // (D + s) / 2 = ε² / (2 (s - D)): the second form has no cancellation when D < 0.
  return D >= 0 ? 0.5 * (D + s) : 0.5 * eps * eps / (s - D);
}

double chi_derivative(double D, double eps) { return 0.5 + 0.5 * D / std::sqrt(eps * eps + D * D); }

Eigen::Vector3d UntanglingEnergy::position(const double* x, int local) const {
  if (local < region_.num_free) return Eigen::Vector3d(x[3 * local], x[3 * local + 1], x[3 * local + 2]);
  return region_.fixed.row(local - region_.num_free).transpose();
}

namespace {

// Columns of the cofactor matrix of J: d det J / d J.
Eigen::Matrix3d cofactor(const Eigen::Matrix3d& J) {
  Eigen::Matrix3d C;
  C.col(0) = J.col(1).cross(J.col(2));
  C.col(1) = J.col(2).cross(J.col(0));
  C.col(2) = J.col(0).cross(J.col(1));
  return C;
}

}  // namespace

double UntanglingEnergy::evaluate(const double* x, double* gradient) const {
  if (gradient) std::fill(gradient, gradient + num_parameters(), 0.0);
  double energy = 0;
  for (size_t t = 0; t < region_.tets.size(); ++t) {
    const auto& tet = region_.tets[t];
    const Eigen::Matrix<double, 4, 3>& G = region_.jacobian_operator[t];
    Eigen::Matrix<double, 3, 4> X;
    for (int i = 0; i < 4; ++i) X.col(i) = position(x, tet[i]);
    const Eigen::Matrix3d J = X * G;
    const double D = J.determinant();
    const double c = chi(D, eps_), c23 = std::cbrt(c * c), dc = chi_derivative(D, eps_);
    const double f = J.squaredNorm() / c23;  // shape: tr(JᵀJ) / χ^{2/3}
    const double g = (D * D + 1) / c;        // volume: (det²J + 1) / χ
    const double w = region_.target_volume[t];
    energy += w * ((1 - theta_) * f + theta_ * g);
    if (!gradient) continue;
    const Eigen::Matrix3d C = cofactor(J);
    // dE/dJ = w [(1-θ) (2J / χ^{2/3} - (2/3) f χ' / χ C) + θ (2D - g χ') / χ C]
    const Eigen::Matrix3d dJ =
        w * ((1 - theta_) * (2.0 / c23) * J +
             ((1 - theta_) * (-2.0 / 3.0) * f * dc / c + theta_ * (2 * D - g * dc) / c) * C);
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
