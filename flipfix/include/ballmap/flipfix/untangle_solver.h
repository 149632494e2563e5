// SPDX-License-Identifier: GPL-3.0-or-later
// Minimization of the untangling energy over one region with Ceres' L-BFGS on the product of
// Euclidean space (interior vertices) and unit spheres (boundary vertices), with ε continuation.
#pragma once

#include <limits>
#include <vector>

#include "ballmap/flipfix/region.h"

namespace ballmap {

struct UntangleOptions {
  double theta = 0.8;              // weight of the volume term (1 - theta: the shape term)
  int fast_outer_iterations = 40;  // inner solves (ε steps) of the fast schedule
  int max_outer_iterations = 300;  // inner solves of Garanzha et al.'s schedule, tried if the fast one fails
  int max_lbfgs_iterations = 300;  // L-BFGS iterations per inner solve
  double energy_tolerance = 1e-3;  // stop once good and E_0 decreases by less than this fraction
  // Tets and triangles evaluated (UntanglingEnergy::work), in all; repair_flips passes what is left
  // of its FlipRepairOptions::work_limit.
  long work_limit = std::numeric_limits<long>::max();
};

struct UntangleResult {
  bool good = false;  // every region tet has det J > its det_floor, every triangle d > 0, every free
                      // interior vertex |x| <= 1 (floating point; the driver certifies exactly)
  int outer_iterations = 0;
  int lbfgs_iterations = 0;
  double min_tet_det = 0, min_face_det = 0, eps = 0;
  long work = 0;  // tets and triangles evaluated
};

// Minimizes E_ε over the free vertices x (3 num_free, in and out) by L-BFGS (Ceres
// GradientProblem) on R³ × ... × S², driving ε to 0. The first solve uses ε = 1 (Garanzha et
// al.'s 3D code; det J is relative to the target volume). After each solve that leaves the
// region bad, ε follows a rule in D_min, the smallest det of the region (tets' det J and
// triangles' d): first the fast schedule, the smaller of their continuation rule
// ε ← 2 sqrt(μ (μ - D_min)), μ = (1 - σ) χ(D_min, ε), σ = max(1 - E/E_prev, 0.1), and their 2D
// listing's ε = sqrt(10⁻¹² + 0.04 min(D_min, 0)²); if that fails within fast_outer_iterations,
// again from the input with their rule alone (slower, ε stays larger, escapes where the fast
// one gets trapped) for up to max_outer_iterations. Once the region is good (every
// det J above its det_floor, every d > 0), ε = 0: E_0 is the barrier +∞ on inverted elements
// (Ceres' line search steps back from them) and the solves only improve the map, until E
// decreases by less than energy_tolerance.
// Returns the latest good state if a later solve lost it. The vertices flagged on_sphere are
// projected on the unit sphere first and after every solve. It ends once work_limit is reached
// (checked between solves and after each L-BFGS iteration): work is counted, not time, so the
// result does not depend on the machine or its load.
UntangleResult untangle(const RegionGeometry& region, std::vector<double>& x, const UntangleOptions& options);

}  // namespace ballmap
