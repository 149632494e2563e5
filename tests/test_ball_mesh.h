// SPDX-License-Identifier: GPL-3.0-or-later
// A tet mesh of the unit ball for the fitting tests: a Kuhn cube grid of [-1,1]³ pushed radially
// onto the ball (x -> x |x|_inf / |x|_2), so its boundary vertices lie on the unit sphere.
#pragma once

#include <gtest/gtest.h>

#include "ballmap/core/geometry.h"
#include "test_meshes.h"

namespace ballmap::testing {

// n cubes per axis (n even keeps the origin a vertex); every tet is checked positive.
inline TetMesh radial_ball(int n) {
  TetMesh m = cube_grid(n, n, n);
  for (int v = 0; v < m.num_vertices(); ++v) {
    const Eigen::Vector3d x = 2 * m.V.row(v).transpose() / n - Eigen::Vector3d::Ones();
    const double r = x.norm();
    m.V.row(v) = (r > 0 ? x * (x.cwiseAbs().maxCoeff() / r) : x).transpose();
  }
  EXPECT_GT(tet_volumes(m).minCoeff(), 0) << "radial ball mesh with an inverted tet";
  return m;
}

}  // namespace ballmap::testing
