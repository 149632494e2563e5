// SPDX-License-Identifier: GPL-3.0-or-later
// Garanzha et al., "Foldover-free maps in 50 lines of code" (ACM TOG 2021): the regularized det χ,
// their 3D energy density with its gradient, and their rule for ε; shared by flipfix/ and fit/.
#pragma once

#include <algorithm>
#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/LU>

namespace ballmap {

// χ(D, ε) = (D + sqrt(ε² + D²)) / 2, evaluated without cancellation for D < 0 (with ε = 0 it is
// D for D >= 0 and a division by zero, +∞ in the energies, for D < 0).
inline double chi(double D, double eps) {
  const double s = std::sqrt(eps * eps + D * D);
  // (D + s) / 2 = ε² / (2 (s - D)): the second form has no cancellation when D < 0.
  return D >= 0 ? 0.5 * (D + s) : 0.5 * eps * eps / (s - D);
}

// dχ/dD = (1 + D / sqrt(ε² + D²)) / 2.
inline double chi_derivative(double D, double eps) { return 0.5 + 0.5 * D / std::sqrt(eps * eps + D * D); }

// Garanzha et al.'s continuation rule after a solve that left some det <= 0: with the energy
// decrease σ = max(1 - E/E_prev, 0.1) and μ = (1 - σ) χ(D_min, ε), ε ← 2 sqrt(μ (μ - D_min)) if
// D_min < μ, else 10⁻¹⁰. D_min: the smallest det.
inline double garanzha_eps(double eps, double e_before, double e_after, double d_min) {
  const double sigma = std::max(1 - e_after / e_before, 0.1);
  const double mu = (1 - sigma) * chi(d_min, eps);
  return d_min < mu ? 2 * std::sqrt(mu * (mu - d_min)) : 1e-10;
}

// The cofactor matrix of J (columns J_1 × J_2, J_2 × J_0, J_0 × J_1): d det J / dJ, also where J is singular.
inline Eigen::Matrix3d det_gradient(const Eigen::Matrix3d& J) {
  Eigen::Matrix3d C;
  C.col(0) = J.col(1).cross(J.col(2));
  C.col(1) = J.col(2).cross(J.col(0));
  C.col(2) = J.col(0).cross(J.col(1));
  return C;
}

// w [(1-θ) tr(JᵀJ) / χ(D, ε)^{2/3} + θ (D² + 1) / χ(D, ε)], D = det J: their shape and volume
// terms in 3D, weighted by w; with dE_dJ non-null also its derivative in J (3 by 3).
inline double foldover_free_energy(const Eigen::Matrix3d& J, double theta, double eps, double w, Eigen::Matrix3d* dE_dJ) {
  const double D = J.determinant();
  const double c = chi(D, eps), c23 = std::cbrt(c * c), dc = chi_derivative(D, eps);
  const double f = J.squaredNorm() / c23;  // shape: tr(JᵀJ) / χ^{2/3}
  const double g = (D * D + 1) / c;        // volume: (det²J + 1) / χ
  if (dE_dJ)  // dE/dJ = w [(1-θ) (2J / χ^{2/3} - (2/3) f χ' / χ C) + θ (2D - g χ') / χ C], C = d det J / dJ
    *dE_dJ = w * ((1 - theta) * (2.0 / c23) * J +
                  ((1 - theta) * (-2.0 / 3.0) * f * dc / c + theta * (2 * D - g * dc) / c) * det_gradient(J));
  return w * ((1 - theta) * f + theta * g);
}

}  // namespace ballmap
