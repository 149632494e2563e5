// SPDX-License-Identifier: GPL-3.0-or-later
// Interpolation of a map [domain] -> R³ by a tensor-product B-spline volume at the tensor grid
// of Greville abscissae (exact for maps in the spline space, O(h^{p+1}) for smooth ones).
#pragma once

#include <functional>

#include "ballmap/core/tensor_volume.h"

namespace ballmap {

// The volume over `bases` that equals f at every (ξ*_i, ξ*_j, ξ*_k).
TensorVolume interpolate(const std::array<BSplineBasis, 3>& bases,
                         const std::function<Eigen::Vector3d(const Eigen::Vector3d&)>& f);

}  // namespace ballmap
