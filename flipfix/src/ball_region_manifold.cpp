// SPDX-License-Identifier: GPL-3.0-or-later
#include "ball_region_manifold.h"

#include <algorithm>

#include <Eigen/Core>

namespace ballmap {

BallRegionManifold::BallRegionManifold(const std::vector<char>& on_sphere) : on_sphere_(on_sphere) {
  for (char s : on_sphere_) {
    tangent_offset_.push_back(tangent_size_);
    tangent_size_ += s ? 2 : 3;
  }
  ambient_size_ = 3 * static_cast<int>(on_sphere_.size());
}

bool BallRegionManifold::Plus(const double* x, const double* delta, double* x_plus_delta) const {
  for (size_t i = 0; i < on_sphere_.size(); ++i) {
    const double* d = delta + tangent_offset_[i];
    if (on_sphere_[i]) {
      if (!sphere_.Plus(x + 3 * i, d, x_plus_delta + 3 * i)) return false;
    } else {
      for (int k = 0; k < 3; ++k) x_plus_delta[3 * i + k] = x[3 * i + k] + d[k];
    }
  }
  return true;
}

bool BallRegionManifold::PlusJacobian(const double* x, double* jacobian) const {
  Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> P(jacobian, ambient_size_,
                                                                                         tangent_size_);
  P.setZero();
  for (size_t i = 0; i < on_sphere_.size(); ++i) {
    if (on_sphere_[i]) {
      Eigen::Matrix<double, 3, 2, Eigen::RowMajor> block;
      if (!sphere_.PlusJacobian(x + 3 * i, block.data())) return false;
      P.block<3, 2>(3 * i, tangent_offset_[i]) = block;
    } else {
      P.block<3, 3>(3 * i, tangent_offset_[i]).setIdentity();
    }
  }
  return true;
}

bool BallRegionManifold::RightMultiplyByPlusJacobian(const double* x, int num_rows, const double* ambient_matrix,
                                                     double* tangent_matrix) const {
  for (size_t i = 0; i < on_sphere_.size(); ++i) {
    Eigen::Matrix<double, 3, 2, Eigen::RowMajor> block;
    if (on_sphere_[i] && !sphere_.PlusJacobian(x + 3 * i, block.data())) return false;
    for (int r = 0; r < num_rows; ++r) {
      const double* a = ambient_matrix + static_cast<size_t>(r) * ambient_size_ + 3 * i;
      double* t = tangent_matrix + static_cast<size_t>(r) * tangent_size_ + tangent_offset_[i];
      if (on_sphere_[i]) {
        Eigen::Map<Eigen::Matrix<double, 1, 2>> projected(t);
        projected = Eigen::Map<const Eigen::Matrix<double, 1, 3>>(a) * block;
      } else {
        std::copy(a, a + 3, t);
      }
    }
  }
  return true;
}

bool BallRegionManifold::Minus(const double* y, const double* x, double* y_minus_x) const {
  for (size_t i = 0; i < on_sphere_.size(); ++i) {
    double* d = y_minus_x + tangent_offset_[i];
    if (on_sphere_[i]) {
      if (!sphere_.Minus(y + 3 * i, x + 3 * i, d)) return false;
    } else {
      for (int k = 0; k < 3; ++k) d[k] = y[3 * i + k] - x[3 * i + k];
    }
  }
  return true;
}

bool BallRegionManifold::MinusJacobian(const double* x, double* jacobian) const {
  Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> M(jacobian, tangent_size_,
                                                                                         ambient_size_);
  M.setZero();
  for (size_t i = 0; i < on_sphere_.size(); ++i) {
    if (on_sphere_[i]) {
      Eigen::Matrix<double, 2, 3, Eigen::RowMajor> block;
      if (!sphere_.MinusJacobian(x + 3 * i, block.data())) return false;
      M.block<2, 3>(tangent_offset_[i], 3 * i) = block;
    } else {
      M.block<3, 3>(tangent_offset_[i], 3 * i).setIdentity();
    }
  }
  return true;
}

}  // namespace ballmap
