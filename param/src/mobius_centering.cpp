// SPDX-License-Identifier: GPL-3.0-or-later
#include "mobius_centering.h"

#include <utility>

#include <Eigen/Dense>

namespace ballmap::sphere {

using Eigen::Matrix3d;
using Eigen::Vector3d;

Vector3d mass_centre(const RowMatrixX3d& X, const Eigen::VectorXd& mass) {
  return (X.transpose() * mass) / mass.sum();
}

double recentre(RowMatrixX3d& X, const Eigen::VectorXd& mass) {
  const Vector3d c = mass_centre(X, mass);
  X.rowwise() -= c.transpose();
  X.rowwise().normalize();
  return c.norm();
}

Vector3d mobius_translate(const Vector3d& x, const Vector3d& c) {
  const Vector3d d = x - c;
  return ((1 - c.squaredNorm()) / d.squaredNorm() * d - c).normalized();
}

namespace {

Matrix3d second_moment(const RowMatrixX3d& X, const Eigen::VectorXd& mass) {
  return X.transpose() * mass.asDiagonal() * X / mass.sum();
}

RowMatrixX3d translated(const RowMatrixX3d& X, const Vector3d& c) {
  RowMatrixX3d Y(X.rows(), 3);
  for (int u = 0; u < X.rows(); ++u) Y.row(u) = mobius_translate(X.row(u).transpose(), c).transpose();
  return Y;
}

}  // namespace

int mobius_centering(RowMatrixX3d& X, const Eigen::VectorXd& mass, double tolerance, int max_steps) {
  constexpr double kMaxStep = 0.5;  // |c| bound: keeps φ_c's expansion at most 9 per step
  constexpr int kHalvings = 30;
  Vector3d mu = mass_centre(X, mass);
  int steps = 0;
  while (steps < max_steps && mu.norm() > tolerance) {
    Vector3d c = 0.5 * (Matrix3d::Identity() - second_moment(X, mass)).ldlt().solve(mu);
    if (c.norm() > kMaxStep) c *= kMaxStep / c.norm();
    RowMatrixX3d Y = translated(X, c);
    Vector3d mu_y = mass_centre(Y, mass);
    for (int halving = 0; halving < kHalvings && mu_y.norm() >= mu.norm(); ++halving) {
      c /= 2;
      Y = translated(X, c);
      mu_y = mass_centre(Y, mass);
    }
    if (mu_y.norm() >= mu.norm()) break;
    X = std::move(Y);
    mu = mu_y;
    ++steps;
  }
  return steps;
}

}  // namespace ballmap::sphere
