// SPDX-License-Identifier: GPL-3.0-or-later
// Gauss–Legendre quadrature on an interval, and the tensor Gauss points of a B-spline volume's
// elements with their weights.
#pragma once

#include <functional>

#include <Eigen/Core>

#include "ballmap/core/tensor_volume.h"

namespace ballmap {

// The n-point rule on [lo, hi] (exact for degree 2n-1): nodes ascending, weights summing to
// hi - lo. Throws std::invalid_argument if n < 1.
void gauss_legendre(int n, double lo, double hi, Eigen::VectorXd& nodes, Eigen::VectorXd& weights);

// Calls f(uvw, weight) at the n³ Gauss points of every element (non-empty knot box) of V.
void for_each_gauss_point(const TensorVolume& V, int n, const std::function<void(const Eigen::Vector3d&, double)>& f);

// f(uvw, J, w) at the same points in the same order, J the Jacobian of V there, evaluated on the
// tensor grid by sum factorization (TensorVolume::for_each_grid_jacobian).
void for_each_gauss_jacobian(const TensorVolume& V, int n,
                             const std::function<void(const Eigen::Vector3d&, const Eigen::Matrix3d&, double)>& f);

}  // namespace ballmap
