// SPDX-License-Identifier: GPL-3.0-or-later
// The parameter manifold of a repair region: R³ for each interior vertex and the unit sphere
// S² (ceres::SphereManifold<3>) for each boundary vertex, as one Ceres manifold.
#pragma once

#include <vector>

#include <ceres/manifold.h>
#include <ceres/sphere_manifold.h>

namespace ballmap {

// Product of R³ (on_sphere[i] = 0) and S² (on_sphere[i] = 1) blocks, in the order of the
// blocks: ambient size 3 #blocks, tangent size 3 #blocks - #spheres. The gradient projection
// (RightMultiplyByPlusJacobian) works block by block instead of forming the dense Jacobian.
class BallRegionManifold final : public ceres::Manifold {
 public:
  explicit BallRegionManifold(const std::vector<char>& on_sphere);

  int AmbientSize() const override { return ambient_size_; }
  int TangentSize() const override { return tangent_size_; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  bool PlusJacobian(const double* x, double* jacobian) const override;
  bool RightMultiplyByPlusJacobian(const double* x, int num_rows, const double* ambient_matrix,
                                   double* tangent_matrix) const override;
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
  bool MinusJacobian(const double* x, double* jacobian) const override;

 private:
  std::vector<char> on_sphere_;
  std::vector<int> tangent_offset_;  // per block
  int ambient_size_ = 0, tangent_size_ = 0;
  ceres::SphereManifold<3> sphere_;
};

}  // namespace ballmap
