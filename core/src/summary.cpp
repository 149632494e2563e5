// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/core/summary.h"

#include <numbers>

#include "ballmap/core/boundary.h"
#include "ballmap/core/geometry.h"

namespace ballmap {

MeshSummary summarize(const TetMesh& mesh) {
  MeshSummary s;
  s.vertices = mesh.num_vertices();
  s.tets = mesh.num_tets();
  const RowMatrixX3i F = boundary_faces(mesh.T);
  s.boundary_triangles = static_cast<int>(F.rows());
  s.boundary_vertices = static_cast<int>(boundary_vertices(F).size());
  const Eigen::VectorXd vol = tet_volumes(mesh);
  s.volume = vol.sum();
  s.min_tet_volume = vol.minCoeff();
  s.max_tet_volume = vol.maxCoeff();
  s.bbox_min = mesh.V.colwise().minCoeff().transpose();
  s.bbox_max = mesh.V.colwise().maxCoeff().transpose();
  const auto angles = dihedral_angles(mesh);
  s.min_dihedral_deg = angles.minCoeff() * 180 / std::numbers::pi;
  s.max_dihedral_deg = angles.maxCoeff() * 180 / std::numbers::pi;
  return s;
}

}  // namespace ballmap
