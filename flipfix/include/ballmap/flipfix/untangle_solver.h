// SPDX-License-Identifier: GPL-3.0-or-later
// Minimization of the untangling energy over one region with Ceres' L-BFGS on the product of
// Euclidean space (interior vertices) and unit spheres (boundary vertices), with ε continuation.
#pragma once

#include <vector>

#include "ballmap/flipfix/region.h"

namespace ballmap {

struct UntangleOptions {
  double theta = 0.5;              // weight of the volume term (1 - theta: the shape term)
  double delta = 1e-3;             // a tet is good when det J > delta
  int max_outer_iterations = 40;   // inner solves (ε steps)
  int max_lbfgs_iterations = 300;  // L-BFGS iterations per inner solve
  double energy_tolerance = 1e-3;  // stop once good and E_0 decreases by less than this fraction
  double time_limit_seconds = 60;
};

struct UntangleResult {
  bool good = false;  // every region tet has det J > delta, every triangle d > 0, every free
                      // interior vertex |x| <= 1 (floating point; the driver certifies exactly)
  int outer_iterations = 0;
  int lbfgs_iterations = 0;
  double min_tet_det = 0, min_face_det = 0, eps = 0;
};

// Minimizes E_ε over the free vertices x (3 num_free, in and out) by L-BFGS (Ceres
// GradientProblem) on R³ × ... × S², driving ε to 0: while the region is not good, each inner
// solve uses the regularization of Garanzha et al.'s listing, ε = sqrt(10⁻¹² + 0.04 min(D_min, 0)²)
// with D_min the smallest det of the region (tets' det J and triangles' d) at its start; once it
// is good, ε = 0: E_0 is the barrier +∞ on inverted elements (Ceres' line search steps back from
// them) and the solves only improve the map, until E decreases by less than energy_tolerance.
// Returns the latest good state if a later solve lost it. The vertices flagged on_sphere are
// projected on the unit sphere first and after every solve.
UntangleResult untangle(const RegionGeometry& region, std::vector<double>& x, const UntangleOptions& options);

}  // namespace ballmap
