// SPDX-License-Identifier: GPL-3.0-or-later
// Detection of the defects of a ball map: tets whose image is inverted or too thin for
// their target volume, and boundary triangles whose image on the sphere faces inward.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "ballmap/core/boundary.h"
#include "ballmap/core/orientation.h"
#include "ballmap/core/tet_mesh.h"

namespace ballmap {

// Target volume of every tet: its source volume scaled by (4π/3) / (total source volume),
// so that the targets sum to the unit ball's volume. #T vector.
// Throws std::invalid_argument naming the first source tet of non-positive volume.
Eigen::VectorXd target_volumes(const TetMesh& source);

// Tets whose image is bad: signed volume <= delta * target (floating point, a threshold).
// T #T by 4, ball #V by 3 image, target #T. Sorted tet indices.
std::vector<int> bad_tets(const RowMatrixX4i& T, const RowMatrixX3d& ball, const Eigen::VectorXd& target,
                          double delta);

// The exact verdicts, inverted_tets() and folded_faces(), are in core/orientation.h.

}  // namespace ballmap
