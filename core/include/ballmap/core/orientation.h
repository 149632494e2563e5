// SPDX-License-Identifier: GPL-3.0-or-later
// Exact orientation predicate for tets (CGAL's filtered exact orient_3), so that
// "inverted", "flat" and "folded" are decided exactly, not by a floating-point threshold.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "ballmap/core/tet_mesh.h"

namespace ballmap {

// Sign of det[b-a, c-a, d-a], computed exactly: +1, 0 or -1.
int orient3d(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
             const Eigen::Vector3d& d);

// Tets of T whose image under X is inverted or flat, decided exactly: orient3d <= 0.
// X #V by 3. Sorted tet indices.
std::vector<int> inverted_tets(const RowMatrixX4i& T, const RowMatrixX3d& X);

// Boundary triangles (a, b, c) of F whose image on the sphere is folded, decided exactly:
// orient3d(0, a, b, c) <= 0, i.e. the outward normal does not point away from the centre.
// Sorted row indices of F.
std::vector<int> folded_faces(const RowMatrixX3i& F, const RowMatrixX3d& X);

}  // namespace ballmap
