// SPDX-License-Identifier: GPL-3.0-or-later
// Error-driven knot lines of the seven-patch layout: the spans under far boundary elements are
// halved on the cube axes they run along, and nothing else changes.
#include <gtest/gtest.h>

#include "ballmap/fit/boundary_refinement.h"

namespace ballmap {
namespace {

BoundaryElementError element(int patch, double lo0, double hi0, double lo1, double hi1, double max) {
  return {PatchSide{patch, Side::back}, {0, 1}, {lo0, lo1}, {hi0, hi1}, max};
}

TEST(BoundaryRefinement, HalvesTheSpansUnderFarElementsOnTheirAxes) {
  const CubedSphereKnots k = CubedSphereKnots::uniform(4);
  // Patch 1 (the shell over x = +a) runs along y (u) and z (v); patch 4 (y = -a) along x (u) and
  // z (v). Both far elements halve z's span [0.75, 1], once.
  const std::vector<BoundaryElementError> errors{element(1, 0.25, 0.5, 0.75, 1.0, 0.03),
                                                 element(4, 0.0, 0.25, 0.75, 1.0, 0.02),
                                                 element(2, 0.5, 0.75, 0.5, 0.75, 0.001)};
  ASSERT_EQ(cubed_sphere_axis(1, 0), 1);
  ASSERT_EQ(cubed_sphere_axis(1, 1), 2);
  ASSERT_EQ(cubed_sphere_axis(4, 0), 0);
  ASSERT_EQ(cubed_sphere_axis(4, 1), 2);
  const CubedSphereKnots r = refine_far_boundary_elements(k, errors, 0.01);
  EXPECT_EQ(r.axes[0], (std::vector<double>{0, 0.125, 0.25, 0.5, 0.75, 1}));  // patch 4's u
  EXPECT_EQ(r.axes[1], (std::vector<double>{0, 0.25, 0.375, 0.5, 0.75, 1}));  // patch 1's u
  EXPECT_EQ(r.axes[2], (std::vector<double>{0, 0.25, 0.5, 0.75, 0.875, 1}));  // both v
  EXPECT_EQ(r.radial, k.radial);
  // The refined lines still give a conforming layout.
  EXPECT_EQ(cubed_sphere_ball(2, r).interfaces.size(), 18u);
  // Nothing beyond the tolerance: unchanged.
  const CubedSphereKnots same = refine_far_boundary_elements(k, errors, 0.05);
  for (int a = 0; a < 3; ++a) EXPECT_EQ(same.axes[a], k.axes[a]);
}

}  // namespace
}  // namespace ballmap
