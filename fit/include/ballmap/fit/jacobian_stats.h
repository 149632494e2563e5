// SPDX-License-Identifier: GPL-3.0-or-later
// Jacobian determinant over the Gauss points or the det J interpolation nodes of a multipatch: the
// volume ∫det J, the extreme and non-positive values of det J, and the scaled Jacobian.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "ballmap/core/multipatch.h"

namespace ballmap {

struct JacobianStats {
  double volume = 0;  // Σ weight·det J: the volume of the solid if det J > 0
  double min_det = 0, max_det = 0;
  long points = 0, nonpositive = 0;  // points, those with det J <= 0
  // Scaled Jacobian det J / (|J_u| |J_v| |J_w|) in [-1, 1] (0 where a column vanishes): its minimum,
  // its mean and its first percentile (the value below which 1 % of the weight lies, to 2⁻¹³),
  // weighted by the quadrature weights; where the minimum is (the first such point, patch by
  // patch, u fastest).
  double min_scaled = 0, mean_scaled = 0, p1_scaled = 0;
  PatchPoint min_scaled_at;
};

// The scaled Jacobian det J / (|J_u| |J_v| |J_w|) of J (columns J_u, J_v, J_w), in [-1, 1]; 0 where
// a column vanishes.
double scaled_jacobian(const Eigen::Matrix3d& J);

// Over the n³ Gauss points of every element of every patch (n >= 1). For a polynomial det J of
// degree 3p-1 per direction, n >= (3p)/2 integrates the volume exactly.
JacobianStats gauss_jacobian_stats(const Multipatch& mp, int n);

// The det J interpolation nodes of one direction: on every element [a, b] (knot span of nonzero
// length) the q + 1 Chebyshev–Lobatto points a + (b - a)(1 - cos(π i / q)) / 2, i = 0 .. q, the
// ends shared with the neighbours once; ascending, q·elements + 1 nodes. q = intervals, 0 for
// 3p - 1: det J is a polynomial of degree 3p - 1 in this direction on every element, so the
// tensor grid of the three directions' nodes determines it there (jacobian_certificate.h).
// Throws std::invalid_argument if intervals < 0.
std::vector<double> jacobian_nodes(const BSplineBasis& basis, int intervals = 0);

// Over the tensor grid of jacobian_nodes (with `intervals`) of the three directions of every
// patch, u fastest. volume and the mean scaled Jacobian: the trapezoidal rule on that grid.
JacobianStats node_jacobian_stats(const Multipatch& mp, int intervals = 0);

}  // namespace ballmap
