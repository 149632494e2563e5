// SPDX-License-Identifier: GPL-3.0-or-later
// Normalization of a solid to the unit ball's size: translate its volume centroid to
// the origin and scale it to total volume 4π/3 (paper §4.4), keeping the transform.
#pragma once

#include <Eigen/Core>

#include "ballmap/core/tet_mesh.h"

namespace ballmap {

// x_normalized = (x_input - center) * scale.
struct Normalization {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double scale = 1;

  RowMatrixX3d to_normalized(const RowMatrixX3d& V) const;
  RowMatrixX3d to_input(const RowMatrixX3d& V) const;
};

// The transform that takes `mesh` to volume 4π/3 centred at the origin.
// Throws std::invalid_argument if the mesh's total volume is not positive.
Normalization normalization_for(const TetMesh& mesh);

// Returns a copy of mesh with V normalized; `transform` (if given) receives the transform.
TetMesh normalized(const TetMesh& mesh, Normalization* transform = nullptr);

}  // namespace ballmap
