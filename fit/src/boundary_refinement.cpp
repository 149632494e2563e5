// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/fit/boundary_refinement.h"

#include <algorithm>
#include <set>

namespace ballmap {

CubedSphereKnots refine_far_boundary_elements(const CubedSphereKnots& knots, const std::vector<BoundaryElementError>& errors,
                                              double tolerance) {
  std::array<std::set<double>, 3> lines;
  for (int axis = 0; axis < 3; ++axis) lines[axis].insert(knots.axes[axis].begin(), knots.axes[axis].end());
  for (const BoundaryElementError& e : errors) {
    if (!(e.max > tolerance)) continue;
    for (int t = 0; t < 2; ++t)
      if (const int axis = cubed_sphere_axis(e.side.patch, e.directions[t]); axis >= 0)
        lines[axis].insert(0.5 * (e.lo[t] + e.hi[t]));
  }
  CubedSphereKnots refined = knots;
  for (int axis = 0; axis < 3; ++axis) refined.axes[axis].assign(lines[axis].begin(), lines[axis].end());
  return refined;
}

}  // namespace ballmap
