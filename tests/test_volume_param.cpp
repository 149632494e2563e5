// SPDX-License-Identifier: GPL-3.0-or-later
// The whole volume-preserving map (Alg. 4) on the project's own shapes: a ball maps to
// itself, every cell gets its vertex's mass, the boundary lands on the sphere, and the
// result does not depend on the number of threads.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include <Eigen/LU>
#include <Eigen/SVD>
#include <oneapi/tbb/global_control.h>

#include "ballmap/core/distortion.h"
#include "ballmap/core/geometry.h"
#include "ballmap/examples/shapes.h"
#include "ballmap/param/volume_param.h"

using namespace ballmap;

namespace {
const TetMesh& ellipsoid() {
  static const TetMesh m = make_example("ellipsoid", 0.25);
  return m;
}
// The rotation R minimizing Σ |R x_i - y_i|² (Kabsch): the sphere map is unique only up to
// a rotation once its mass centre is fixed.
Eigen::Matrix3d best_rotation(const RowMatrixX3d& X, const RowMatrixX3d& Y) {
  const Eigen::Matrix3d C = Y.transpose() * X;
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(C, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() > 0 ? 1 : -1;
  return svd.matrixU() * D * svd.matrixV().transpose();
}
}  // namespace

TEST(VolumeParam, BallMapsNearlyToItself) {
  const TetMesh ball = make_example("ball", 0.25);
  const BallMapResult r = volume_preserving_map(ball);
  ASSERT_TRUE(r.omt.converged);
  // Up to a rotation, the normalized ball is the unit ball but for the mesher's inscribed-polyhedron deficit.
  const Eigen::Matrix3d R = best_rotation(r.source.V, r.ball);
  double max_move = 0;
  for (int v = 0; v < ball.num_vertices(); ++v)
    max_move = std::max(max_move, (r.ball.row(v).transpose() - R * r.source.V.row(v).transpose()).norm());
  EXPECT_LT(max_move, 0.15);
  const MapDistortion d = map_distortion(r.source, r.ball);
  EXPECT_EQ(d.inverted_tets, 0);
  EXPECT_LT(std::abs(d.volume.p50), 0.05);
  EXPECT_LT(d.volume.p95 - d.volume.p5, 0.6);
}

TEST(VolumeParam, EllipsoidCellsCarryTheVertexMasses) {
  BallMapOptions options;
  options.omt.tolerance = 1e-9;
  const BallMapResult r = volume_preserving_map(ellipsoid(), options);
  ASSERT_TRUE(r.omt.converged);
  EXPECT_EQ(r.omt.empty_cells, 0);
  EXPECT_NEAR(r.masses.sum(), 4 * std::numbers::pi / 3, 1e-12);
  for (int v = 0; v < r.masses.size(); ++v)
    ASSERT_LE(std::abs(r.omt.volumes[v] - r.masses[v]), 1e-9 * r.masses[v]) << "vertex " << v;
  EXPECT_EQ(r.sphere.folded_triangles, 0);
  for (int v : r.boundary_vertices) EXPECT_NEAR(r.ball.row(v).norm(), 1.0, 1e-12);
  for (int v = 0; v < r.ball.rows(); ++v) EXPECT_LE(r.ball.row(v).norm(), 1 + 1e-12);
  // The OMT map concentrates the volume distortion of the harmonic map near zero.
  const MapDistortion harmonic = map_distortion(r.source, r.harmonic.X), final_map = map_distortion(r.source, r.ball);
  EXPECT_LT(final_map.volume.p95 - final_map.volume.p5, harmonic.volume.p95 - harmonic.volume.p5);
}

TEST(VolumeParam, SameResultWithOneOrTwoThreads) {
  BallMapResult one, two;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    one = volume_preserving_map(ellipsoid());
  }
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    two = volume_preserving_map(ellipsoid());
  }
  EXPECT_EQ(one.ball, two.ball);
  EXPECT_EQ(one.omt.heights, two.omt.heights);
  EXPECT_EQ(one.harmonic.X, two.harmonic.X);
}

TEST(VolumeParam, ThinArmsConvergeFromBothStarts) {
  // The starfish's arm tips: the conformal sphere map (the paper's harmonic map) shrinks them
  // exponentially, so the OMT starts with tiny cells and needs damped steps ~2^-21; the
  // progressive default does not squeeze them, and the OMT takes near-full steps at once.
  const TetMesh starfish = make_example("starfish");
  BallMapOptions paper;
  paper.sphere.method = SphereMethod::Conformal;
  const BallMapResult conformal = volume_preserving_map(starfish, paper);
  ASSERT_TRUE(conformal.omt.converged) << "max relative cell error " << conformal.omt.max_rel_error;
  EXPECT_EQ(conformal.omt.empty_cells, 0);
  EXPECT_LT(conformal.omt.history[1].step, 1e-4);  // damping was needed
  EXPECT_EQ(conformal.omt.history.back().step, 1.0);  // and the end is full Newton steps
  EXPECT_LE(conformal.omt.iterations, 30);

  const BallMapResult progressive = volume_preserving_map(starfish);
  EXPECT_EQ(progressive.sphere.method, "progressive");
  ASSERT_TRUE(progressive.omt.converged) << "max relative cell error " << progressive.omt.max_rel_error;
  EXPECT_EQ(progressive.omt.empty_cells, 0);
  EXPECT_GT(progressive.omt.history[1].step, 1e-3);
  EXPECT_LE(progressive.omt.iterations, 10);
  EXPECT_GT(map_distortion(progressive.source, progressive.harmonic.X).volume.min,
            map_distortion(conformal.source, conformal.harmonic.X).volume.min + 10);  // e^10 less squeezed
}
