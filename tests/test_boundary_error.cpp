// SPDX-License-Identifier: GPL-3.0-or-later
// The boundary error of a spline volume against a surface: zero on the surface itself, the
// offset for a surface moved outward, relative to the surface's bounding-box diagonal.
#include <gtest/gtest.h>

#include <cmath>

#include "ballmap/fit/boundary_error.h"
#include "ballmap/fit/cubed_sphere.h"
#include "test_sphere_surface.h"

namespace ballmap {
namespace {

// The trilinear unit cube [0,1]³ as one patch.
Multipatch unit_cube() {
  const BSplineBasis b = BSplineBasis::uniform(1, 1);
  Eigen::Matrix<double, Eigen::Dynamic, 3> P(8, 3);
  for (int k = 0, r = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 2; ++i) P.row(r++) << i, j, k;
  return build_multipatch({TensorVolume({b, b, b}, P)});
}

// The surface of the cube [lo, hi]³ as 12 outward triangles.
void cube_surface(double lo, double hi, RowMatrixX3d& V, RowMatrixX3i& F) {
  V.resize(8, 3);
  for (int k = 0, r = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 2; ++i) V.row(r++) << (i ? hi : lo), (j ? hi : lo), (k ? hi : lo);
  F.resize(12, 3);
  F << 0, 2, 3, 0, 3, 1, 4, 5, 7, 4, 7, 6, 0, 1, 5, 0, 5, 4, 2, 6, 7, 2, 7, 3, 0, 4, 6, 0, 6, 2, 1, 3, 7, 1, 7, 5;
}

TEST(BoundaryError, ZeroOnTheSurfaceItself) {
  RowMatrixX3d V;
  RowMatrixX3i F;
  cube_surface(0, 1, V, F);
  const BoundaryError e = spline_boundary_error(unit_cube(), V, F, 3);
  EXPECT_EQ(e.samples, 6 * 4 * 4);
  EXPECT_LT(e.max, 1e-15);
  EXPECT_NEAR(e.diagonal, std::sqrt(3.0), 1e-15);
}

TEST(BoundaryError, TheOffsetOfAMovedSurface) {
  RowMatrixX3d V;
  RowMatrixX3i F;
  const double delta = 0.01;
  cube_surface(-delta, 1 + delta, V, F);
  const BoundaryError e = spline_boundary_error(unit_cube(), V, F, 4);
  EXPECT_NEAR(e.max, delta, 1e-14);  // every boundary point is delta from its nearest face
  EXPECT_NEAR(e.rms, delta, 1e-14);
  EXPECT_NEAR(e.max_rel, delta / ((1 + 2 * delta) * std::sqrt(3.0)), 1e-14);
}

TEST(BoundaryError, NamesWhereTheMaxIs) {
  // The cube's corner control point (1,1,1) moved outward by δ(1,1,1): the farthest boundary
  // point is that corner, δ√3 from the cube's surface.
  RowMatrixX3d V;
  RowMatrixX3i F;
  cube_surface(0, 1, V, F);
  Multipatch mp = unit_cube();
  const double delta = 0.05;
  mp.patches[0].control.row(7) += Eigen::RowVector3d::Constant(delta);
  const BoundaryError e = spline_boundary_error(mp, V, F, 4);
  EXPECT_NEAR(e.max, delta * std::sqrt(3.0), 1e-14);
  EXPECT_EQ(e.max_side.patch, 0);
  EXPECT_TRUE(e.max_uvw.isApprox(Eigen::Vector3d::Ones(), 1e-15));
  EXPECT_TRUE(e.max_point.isApprox(Eigen::Vector3d::Constant(1 + delta), 1e-15));
  EXPECT_NE(e.max_side.side, Side::west);  // the corner lies on an east, north or back side only
}

TEST(BoundaryError, TheCubedSphereAgainstAnInscribedPolyhedronConverges) {
  // The surface: the sphere's triangles of a fine exact sample (the shells' back sides); the
  // spline ball's boundary approaches the sphere, so the error falls under refinement.
  RowMatrixX3d V;
  RowMatrixX3i F;
  sphere_surface(64, V, F);
  const double coarse = spline_boundary_error(cubed_sphere_ball(2, 2), V, F).max;
  const double fine = spline_boundary_error(cubed_sphere_ball(2, 4), V, F).max;
  EXPECT_LT(fine, coarse / 4);
  EXPECT_LT(fine, 2e-3);
}

TEST(BoundaryError, PerElementMaximaFindTheFarElement) {
  // A cube of 2 x 2 x 2 trilinear elements whose control point over the middle of the east side
  // (u = 1, v = w = 1/2) moves out by δ: the four east elements around it reach δ there, the rest
  // of the boundary stays on the surface.
  RowMatrixX3d V;
  RowMatrixX3i F;
  cube_surface(0, 1, V, F);
  const BSplineBasis b = BSplineBasis::uniform(1, 2);
  Eigen::Matrix<double, Eigen::Dynamic, 3> P(27, 3);
  for (int k = 0, r = 0; k < 3; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i) P.row(r++) << i / 2.0, j / 2.0, k / 2.0;
  const double delta = 0.03;
  P(2 + 3 * (1 + 3 * 1), 0) += delta;
  const Multipatch mp = build_multipatch({TensorVolume({b, b, b}, P)});
  const std::vector<BoundaryElementError> errors = boundary_element_errors(mp, V, F, 4);
  ASSERT_EQ(errors.size(), 6u * 4u);
  int far = 0;
  for (const BoundaryElementError& e : errors) {
    if (e.side.side == Side::east) {
      EXPECT_EQ(e.directions, (std::array<int, 2>{1, 2}));
      EXPECT_NEAR(e.max, delta, 1e-15);  // each of the four touches the moved point
      ++far;
    } else {
      EXPECT_LT(e.max, 1e-15) << side_name(e.side.side);
    }
    EXPECT_NEAR(e.hi[0] - e.lo[0], 0.5, 1e-15);
  }
  EXPECT_EQ(far, 4);
  EXPECT_NEAR(spline_boundary_error(mp, V, F, 4).max, delta, 1e-15);
}

TEST(BoundaryError, BadInputThrows) {
  RowMatrixX3d V;
  RowMatrixX3i F;
  cube_surface(0, 1, V, F);
  EXPECT_THROW(spline_boundary_error(unit_cube(), V, RowMatrixX3i(0, 3)), std::invalid_argument);
  EXPECT_THROW(spline_boundary_error(unit_cube(), V, F, 0), std::invalid_argument);
}

}  // namespace
}  // namespace ballmap
