// SPDX-License-Identifier: GPL-3.0-or-later
// Jacobian determinant over the Gauss points or a uniform sample of a multipatch: the volume
// ∫det J, the extreme and non-positive values of det J, and the scaled Jacobian.
#pragma once

#include <vector>

#include "ballmap/fit/multipatch.h"

namespace ballmap {

struct JacobianStats {
  double volume = 0;  // Σ weight·det J: the volume of the solid if det J > 0
  double min_det = 0, max_det = 0;
  long points = 0, nonpositive = 0;  // points, those with det J <= 0
  // Scaled Jacobian det J / (|J_u| |J_v| |J_w|) in [-1, 1] (0 where a column vanishes): its minimum
  // and its mean (weighted by the quadrature weights over Gauss points, plain over a uniform sample).
  double min_scaled = 0, mean_scaled = 0;
};

// Over the n³ Gauss points of every element of every patch (n >= 1). For a polynomial det J of
// degree 3p-1 per direction, n >= (3p)/2 integrates the volume exactly.
JacobianStats gauss_jacobian_stats(const Multipatch& mp, int n);

// Over the m³ points of the uniform grid of every patch's parameter box, corners and sides
// included (m >= 2): the products of uniform_sample_parameters of the three directions, u fastest.
// volume is the mean det J times the parameter volume, a rough estimate.
JacobianStats uniform_jacobian_stats(const Multipatch& mp, int m);

// The m parameters lo + (hi - lo) i / (m - 1), i = 0 .. m-1, of basis's range: one direction of
// uniform_jacobian_stats's grid. Throws std::invalid_argument if m < 2.
std::vector<double> uniform_sample_parameters(const BSplineBasis& basis, int m);

}  // namespace ballmap
