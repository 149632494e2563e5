// SPDX-License-Identifier: GPL-3.0-or-later
// The volume-preserving map with the default start on the stress shapes (thin arms of aspect 4 to
// 32, a tool's shaft, a hand) and the shared S models: converged, no empty cell, no inverted tet or
// folded triangle after the repair, the boundary on the sphere; the conformal start failing honestly.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "ballmap/core/orientation.h"
#include "ballmap/examples/shapes.h"
#include "ballmap/flipfix/flip_repair.h"
#include "ballmap/param/volume_param.h"

#include "test_shared_models.h"

using namespace ballmap;

namespace {

// The default map of mesh, then the flip repair: what the Done-when of the thin-parts issue asks.
void expect_mapped_and_repaired(const TetMesh& mesh, const std::string& name) {
  BallMapResult r = volume_preserving_map(mesh);
  EXPECT_EQ(r.sphere.method, "progressive") << name;
  EXPECT_EQ(r.sphere.folded_triangles, 0) << name;
  ASSERT_TRUE(r.omt.converged) << name << ": OMT stopped after " << r.omt.iterations
                               << " iterations at max relative cell error " << r.omt.max_rel_error;
  EXPECT_LE(r.omt.max_rel_error, 1e-6) << name;
  EXPECT_EQ(r.omt.empty_cells, 0) << name;
  EXPECT_LE(r.omt.iterations, 20) << name;

  const FlipRepairReport repair = repair_flips(r.source, r.ball, r.boundary_vertices);
  EXPECT_EQ(repair.inverted_after, 0) << name;
  EXPECT_EQ(repair.folded_after, 0) << name;
  EXPECT_TRUE(inverted_tets(r.source.T, r.ball).empty()) << name;
  double off_sphere = 0;
  for (int v : r.boundary_vertices) off_sphere = std::max(off_sphere, std::abs(r.ball.row(v).norm() - 1));
  EXPECT_LE(off_sphere, 1e-12) << name;
}

class StressMap : public testing::TestWithParam<std::string> {};

TEST_P(StressMap, DefaultStartConvergesAndRepairsEveryFlip) {
  expect_mapped_and_repaired(make_example(GetParam()), GetParam());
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

TEST(StressMapSharedData, DefaultStartConvergesAndRepairsEveryFlipOfEverySmallModel) {
  if (!std::filesystem::is_directory(shared_tets_dir())) GTEST_SKIP() << "shared data not found at " << shared_tets_dir();
  const auto meshes = shared_small_meshes();
  ASSERT_FALSE(meshes.empty());
  for (const auto& [name, mesh] : meshes) expect_mapped_and_repaired(mesh, name);
}

}  // namespace
