// SPDX-License-Identifier: GPL-3.0-or-later
// The isoparametric element kernel: the basis functions of a B-spline volume nonzero at a
// parameter point, their values and gradients, and the geometry's point and Jacobian there.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "ballmap/core/tensor_volume.h"

namespace ballmap {

struct VolumeBasisAt {
  std::vector<int> local;        // nl = Π(p_d+1) control indices of V, u fastest
  Eigen::VectorXd values;        // nl: N_a(uvw)
  Eigen::Matrix3Xd derivatives;  // 3 by nl: ∂N_a/∂(u,v,w)
  Eigen::Vector3d point;         // x(uvw) = Σ N_a P_a
  Eigen::Matrix3d jacobian;      // ∂x/∂(u,v,w), column d = Σ ∂N_a/∂(direction d) P_a

  // 3 by nl: the physical gradients ∇_x N_a = J^{-T} ∂N_a/∂(u,v,w) (J must be invertible).
  Eigen::Matrix3Xd gradients() const;
};

// At uvw in V's parameter box (throws std::out_of_range outside it).
VolumeBasisAt volume_basis_at(const TensorVolume& V, const Eigen::Vector3d& uvw);

}  // namespace ballmap
