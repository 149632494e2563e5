// SPDX-License-Identifier: GPL-3.0-or-later
// Tet geometry over a TetMesh: signed volumes, dihedral angles, vertex masses
// (paper eq. 28), total volume and the volume centroid.
#pragma once

#include <Eigen/Core>

#include "ballmap/core/tet_mesh.h"

namespace ballmap {

// Signed volume det[b-a, c-a, d-a] / 6 (paper §4.4); positive for a positively oriented tet.
double signed_volume(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                     const Eigen::Vector3d& d);

// Signed volume of every tet: #T vector.
Eigen::VectorXd tet_volumes(const TetMesh& mesh);

// The six dihedral angles (radians) of every tet: #T by 6. Column k is the angle at the
// tet edge kTetEdges[k] = (i, j): the angle between the two faces that contain that edge.
Eigen::Matrix<double, Eigen::Dynamic, 6> dihedral_angles(const TetMesh& mesh);
inline constexpr int kTetEdges[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};

// Dihedral angles of one tet, in the kTetEdges order.
Eigen::Matrix<double, 6, 1> tet_dihedral_angles(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                                const Eigen::Vector3d& c, const Eigen::Vector3d& d);

// Per-vertex mass A_u = 1/4 Σ volumes of the tets incident to u (paper eq. 28): #V vector.
// The masses sum to the total volume.
Eigen::VectorXd vertex_masses(const TetMesh& mesh);

// Σ of the signed tet volumes.
double total_volume(const TetMesh& mesh);

// Centroid of the solid (volume-weighted tet centroids); requires total_volume != 0.
Eigen::Vector3d volume_centroid(const TetMesh& mesh);

}  // namespace ballmap
