// SPDX-License-Identifier: GPL-3.0-or-later
// MeshSummary: the facts `ballmap check` and `ballmap info` print about a valid mesh:
// counts, volume, bounding box, dihedral angle range.
#pragma once

#include <Eigen/Core>

#include "ballmap/core/tet_mesh.h"

namespace ballmap {

struct MeshSummary {
  int vertices = 0, tets = 0, boundary_vertices = 0, boundary_triangles = 0;
  double volume = 0;
  Eigen::Vector3d bbox_min = Eigen::Vector3d::Zero(), bbox_max = Eigen::Vector3d::Zero();
  double min_dihedral_deg = 0, max_dihedral_deg = 0;
  double min_tet_volume = 0, max_tet_volume = 0;
};

// Summary of a mesh that passed check_mesh().
MeshSummary summarize(const TetMesh& mesh);

}  // namespace ballmap
