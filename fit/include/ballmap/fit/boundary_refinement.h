// SPDX-License-Identifier: GPL-3.0-or-later
// Error-driven refinement of the seven-patch layout: the knot spans under the boundary elements
// that lie far from the input surface are halved along whole cube axes, so the layout stays conforming.
#pragma once

#include <vector>

#include "ballmap/fit/boundary_error.h"
#include "ballmap/fit/cubed_sphere.h"

namespace ballmap {

// `knots` with the midpoint of every span inserted that lies under an element of `errors` (of a
// seven-patch spline on these knot lines) with max > tolerance: each such element's two
// tangential spans are halved on the cube axes they run along (cubed_sphere_axis). The radial
// lines are kept. Returns `knots` unchanged if no element exceeds the tolerance.
CubedSphereKnots refine_far_boundary_elements(const CubedSphereKnots& knots, const std::vector<BoundaryElementError>& errors,
                                              double tolerance);

}  // namespace ballmap
