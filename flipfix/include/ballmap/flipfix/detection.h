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

// The smallest acceptable det J (image volume / target volume) of every tet: delta, except 0
// for a tet whose four vertices are all on the sphere (on_sphere: #V flags). Such a tet is
// inscribed in the unit sphere: with edges of length h its volume is O(h⁴), not O(h³) (two of
// its faces on the sphere are a crease of height O(h²)), so det J > delta can be infeasible;
// it only has to be positively oriented. #T vector.
Eigen::VectorXd det_floors(const RowMatrixX4i& T, const std::vector<char>& on_sphere, double delta);

// Tets whose image is bad: signed volume <= floor * target (floating point, a threshold).
// T #T by 4, ball #V by 3 image, target and floor #T (det_floors). Sorted tet indices.
std::vector<int> bad_tets(const RowMatrixX4i& T, const RowMatrixX3d& ball, const Eigen::VectorXd& target,
                          const Eigen::VectorXd& floor);

// The exact verdicts, inverted_tets() and folded_faces(), are in core/orientation.h.

}  // namespace ballmap
