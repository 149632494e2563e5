// SPDX-License-Identifier: GPL-3.0-or-later
// Distortion statistics of a map (§5.4): log volume and dihedral-angle ratios, inverted tets,
// and the summary statistics.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "ballmap/core/distortion.h"
#include "ballmap/core/geometry.h"
#include "test_meshes.h"

using namespace ballmap;
using ballmap::testing::cube_grid;

namespace {

double max_abs(const std::vector<double>& v) {
  double m = 0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

// The cube grid, jittered so that its tets are not all congruent.
TetMesh irregular_grid() {
  TetMesh m = cube_grid(3, 2, 2);
  for (int v = 0; v < m.num_vertices(); ++v)
    m.V.row(v) += 0.06 * Eigen::RowVector3d(std::sin(3.1 * v), std::cos(1.7 * v), std::sin(0.9 * v + 1));
  return m;
}

}  // namespace

TEST(Describe, PercentilesOfKnownData) {
  // 0, 1, ..., 100 shuffled: the p-quantile is 100·p exactly.
  std::vector<double> values(101);
  std::iota(values.begin(), values.end(), 0.0);
  std::reverse(values.begin(), values.begin() + 50);
  const DistributionStats s = describe(values);
  EXPECT_EQ(s.count, 101);
  EXPECT_DOUBLE_EQ(s.mean, 50);
  EXPECT_DOUBLE_EQ(s.p5, 5);
  EXPECT_DOUBLE_EQ(s.p50, 50);
  EXPECT_DOUBLE_EQ(s.p95, 95);
  EXPECT_DOUBLE_EQ(s.min, 0);
  EXPECT_DOUBLE_EQ(s.max, 100);
  EXPECT_NEAR(s.std, std::sqrt((101.0 * 101.0 - 1) / 12), 1e-12);  // population std of 0..n-1
}

TEST(Describe, InterpolatesBetweenOrderStatistics) {
  // Sorted 1, 2, 3, 4: position p·3 between order statistics (numpy's "linear").
  const DistributionStats s = describe({4, 1, 3, 2});
  EXPECT_DOUBLE_EQ(s.p50, 2.5);
  EXPECT_NEAR(s.p5, 1.15, 1e-15);
  EXPECT_NEAR(s.p95, 3.85, 1e-15);
  EXPECT_DOUBLE_EQ(s.std, std::sqrt(1.25));
}

TEST(Describe, EmptyAndSingle) {
  const DistributionStats empty = describe({});
  EXPECT_EQ(empty.count, 0);
  EXPECT_EQ(empty.mean, 0);
  EXPECT_EQ(empty.std, 0);
  const DistributionStats one = describe({-2.5});
  EXPECT_EQ(one.count, 1);
  EXPECT_EQ(one.p5, -2.5);
  EXPECT_EQ(one.p95, -2.5);
  EXPECT_EQ(one.std, 0);
}

TEST(MapDistortion, IdentityIsZero) {
  const TetMesh m = irregular_grid();
  const MapDistortion d = map_distortion(m, m.V);
  EXPECT_EQ(d.inverted_tets, 0);
  EXPECT_EQ(d.log_volume_ratio.size(), m.num_tets());
  EXPECT_EQ(d.log_volume_ratio.cwiseAbs().maxCoeff(), 0);
  ASSERT_EQ(d.log_angle_ratio.size(), 6u * m.num_tets());
  EXPECT_EQ(max_abs(d.log_angle_ratio), 0);
  EXPECT_EQ(d.volume.count, m.num_tets());
  EXPECT_EQ(d.angle.count, 6 * m.num_tets());
  EXPECT_EQ(d.volume.mean, 0);
  EXPECT_EQ(d.angle.std, 0);
}

TEST(MapDistortion, UniformScalingByTwoIsExact) {
  // Scaling by 2 is exact in floating point: volumes grow by 8 exactly, angles are unchanged.
  const TetMesh m = irregular_grid();
  const MapDistortion d = map_distortion(m, 2.0 * m.V);
  for (int t = 0; t < m.num_tets(); ++t) EXPECT_DOUBLE_EQ(d.log_volume_ratio[t], 3 * std::log(2.0)) << "tet " << t;
  EXPECT_EQ(max_abs(d.log_angle_ratio), 0);
  EXPECT_DOUBLE_EQ(d.volume.mean, 3 * std::log(2.0));
  EXPECT_NEAR(d.volume.std, 0, 1e-15);
}

TEST(MapDistortion, UniformScalingAndTranslation) {
  const TetMesh m = irregular_grid();
  const double s = 0.37;
  const RowMatrixX3d image = (s * m.V).rowwise() + Eigen::RowVector3d(5, -2, 1);
  const MapDistortion d = map_distortion(m, image);
  EXPECT_LT((d.log_volume_ratio.array() - 3 * std::log(s)).abs().maxCoeff(), 1e-12);
  EXPECT_LT(max_abs(d.log_angle_ratio), 1e-12);
}

TEST(MapDistortion, ShearKeepsVolumesChangesAngles) {
  const TetMesh m = irregular_grid();
  Eigen::Matrix3d shear = Eigen::Matrix3d::Identity();
  shear(0, 1) = 0.8;  // x += 0.8 y: determinant 1
  const RowMatrixX3d image = m.V * shear.transpose();
  const MapDistortion d = map_distortion(m, image);
  EXPECT_EQ(d.inverted_tets, 0);
  EXPECT_LT(d.log_volume_ratio.cwiseAbs().maxCoeff(), 1e-13);
  EXPECT_GT(max_abs(d.log_angle_ratio), 0.1);
  EXPECT_GT(d.angle.std, 0.01);
}

TEST(MapDistortion, InvertedTetsAreCountedAndExcluded) {
  // A mirror image inverts every tet.
  const TetMesh m = irregular_grid();
  RowMatrixX3d mirror = m.V;
  mirror.col(0) *= -1;
  const MapDistortion all = map_distortion(m, mirror);
  EXPECT_EQ(all.inverted_tets, m.num_tets());
  EXPECT_EQ(all.volume.count, 0);
  EXPECT_TRUE(all.log_angle_ratio.empty());
  EXPECT_TRUE(all.log_volume_ratio.array().isNaN().all());

  // Two tets sharing face 0-1-2; pushing the apex 3 through the face inverts one of them.
  TetMesh pair;
  pair.V.resize(5, 3);
  pair.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0.2, 0.2, 1, 0.2, 0.2, -1;
  pair.T.resize(2, 4);
  pair.T << 0, 1, 2, 3, 0, 2, 1, 4;
  ASSERT_GT(tet_volumes(pair).minCoeff(), 0);
  RowMatrixX3d image = pair.V;
  image.row(3) << 0.2, 0.2, -0.5;
  const MapDistortion d = map_distortion(pair, image);
  EXPECT_EQ(d.inverted_tets, 1);
  EXPECT_EQ(d.inverted, (std::vector<char>{1, 0}));
  EXPECT_TRUE(std::isnan(d.log_volume_ratio[0]));
  EXPECT_EQ(d.log_volume_ratio[1], 0);
  EXPECT_EQ(d.volume.count, 1);
  EXPECT_EQ(d.angle.count, 6);

  // A flat image tet is not positively oriented either (exact predicate).
  image.row(3) << 0.2, 0.2, 0;
  EXPECT_EQ(map_distortion(pair, image).inverted_tets, 1);
}

TEST(MapDistortion, RejectsBadInput) {
  const TetMesh m = irregular_grid();
  EXPECT_THROW(map_distortion(m, m.V.topRows(3)), std::invalid_argument);
  TetMesh flipped = m;
  std::swap(flipped.T(2, 1), flipped.T(2, 2));
  EXPECT_THROW(map_distortion(flipped, flipped.V), std::invalid_argument);
}
