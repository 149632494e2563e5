// SPDX-License-Identifier: GPL-3.0-or-later
// Jacobian determinant over the Gauss points of a multipatch: the volume ∫det J and the extreme
// and non-positive values of det J.
#pragma once

#include "ballmap/fit/multipatch.h"

namespace ballmap {

struct JacobianStats {
  double volume = 0;  // Σ weight·det J: the volume of the solid if det J > 0
  double min_det = 0, max_det = 0;
  long points = 0, nonpositive = 0;  // Gauss points, those with det J <= 0
};

// Over the n³ Gauss points of every element of every patch (n >= 1). For a polynomial det J of
// degree 3p-1 per direction, n >= (3p)/2 integrates the volume exactly.
JacobianStats gauss_jacobian_stats(const Multipatch& mp, int n);

}  // namespace ballmap
