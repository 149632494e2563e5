// SPDX-License-Identifier: GPL-3.0-or-later
// The volume-preserving map with the default start on the stress shapes (thin arms of aspect 4 to
// 32, a tool's shaft, a hand): converged, no empty cell, no inverted tet or folded triangle after
// the repair, the boundary on the sphere; and the paper's conformal start failing honestly.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "ballmap/core/orientation.h"
#include "ballmap/examples/shapes.h"
#include "ballmap/flipfix/flip_repair.h"
#include "ballmap/param/volume_param.h"

using namespace ballmap;

namespace {

class StressMap : public testing::TestWithParam<std::string> {};

TEST_P(StressMap, DefaultStartConvergesAndRepairsEveryFlip) {
  const TetMesh mesh = make_example(GetParam());
  BallMapResult r = volume_preserving_map(mesh);
  EXPECT_EQ(r.sphere.method, "progressive");
  EXPECT_EQ(r.sphere.folded_triangles, 0);
  ASSERT_TRUE(r.omt.converged) << "OMT stopped after " << r.omt.iterations << " iterations at max relative cell error "
                               << r.omt.max_rel_error;
  EXPECT_LE(r.omt.max_rel_error, 1e-6);
  EXPECT_EQ(r.omt.empty_cells, 0);
  EXPECT_LE(r.omt.iterations, 20);

  const FlipRepairReport repair = repair_flips(r.source, r.ball, r.boundary_vertices);
  EXPECT_EQ(repair.inverted_after, 0);
  EXPECT_EQ(repair.folded_after, 0);
  EXPECT_TRUE(inverted_tets(r.source.T, r.ball).empty());
  double off_sphere = 0;
  for (int v : r.boundary_vertices) off_sphere = std::max(off_sphere, std::abs(r.ball.row(v).norm() - 1));
  EXPECT_LE(off_sphere, 1e-12);
}

INSTANTIATE_TEST_SUITE_P(Shapes, StressMap, testing::Values("arms4", "arms8", "arms16", "arms32", "tool", "hand"));

TEST(StressMapConformal, SqueezedArmsEndUnconvergedWithoutThrowing) {
  // From the conformal start the arms of aspect 32 collapse to equal points in double precision:
  // the map reports it (no OMT sites there) instead of throwing.
  BallMapOptions options;
  options.sphere.method = SphereMethod::Conformal;
  const BallMapResult r = volume_preserving_map(make_example("arms32"), options);
  EXPECT_FALSE(r.omt.converged);
  EXPECT_GT(r.omt.empty_cells, 0);
  EXPECT_EQ(r.ball.rows(), r.source.V.rows());
}

}  // namespace
