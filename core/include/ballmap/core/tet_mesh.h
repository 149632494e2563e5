// SPDX-License-Identifier: GPL-3.0-or-later
// TetMesh: a tetrahedral mesh as two Eigen matrices, libigl style.
// V is #V by 3 vertex positions, T is #T by 4 zero-based vertex indices.
#pragma once

#include <Eigen/Core>

namespace ballmap {

using RowMatrixX3d = Eigen::Matrix<double, Eigen::Dynamic, 3>;
using RowMatrixX4i = Eigen::Matrix<int, Eigen::Dynamic, 4>;
using RowMatrixX3i = Eigen::Matrix<int, Eigen::Dynamic, 3>;  // triangles

struct TetMesh {
  RowMatrixX3d V;  // #V by 3 vertex positions
  RowMatrixX4i T;  // #T by 4 vertex indices into V (zero-based); positive orientation:
                   // det[b-a, c-a, d-a] > 0 for tet (a, b, c, d)

  int num_vertices() const { return static_cast<int>(V.rows()); }
  int num_tets() const { return static_cast<int>(T.rows()); }
};

}  // namespace ballmap
