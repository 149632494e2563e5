// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/core/geometry.h"

#include <cmath>

#include <Eigen/Geometry>

#include "ballmap/core/boundary.h"

namespace ballmap {

namespace {
Eigen::Vector3d vertex(const TetMesh& mesh, int t, int k) { return mesh.V.row(mesh.T(t, k)).transpose(); }
}  // namespace

double signed_volume(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                     const Eigen::Vector3d& d) {
  return (b - a).dot((c - a).cross(d - a)) / 6.0;
}

Eigen::VectorXd tet_volumes(const TetMesh& mesh) {
  Eigen::VectorXd vol(mesh.num_tets());
  for (int t = 0; t < mesh.num_tets(); ++t)
    vol[t] = signed_volume(vertex(mesh, t, 0), vertex(mesh, t, 1), vertex(mesh, t, 2), vertex(mesh, t, 3));
  return vol;
}

Eigen::Matrix<double, 6, 1> tet_dihedral_angles(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                                const Eigen::Vector3d& c, const Eigen::Vector3d& d) {
  const Eigen::Vector3d p[4] = {a, b, c, d};
  // n[k]: normal of the face opposite vertex k, outward for a positively oriented tet.
  Eigen::Vector3d n[4];
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector3d& x = p[kTetFaces[k][0]];
    n[k] = (p[kTetFaces[k][1]] - x).cross(p[kTetFaces[k][2]] - x);
  }
  Eigen::Matrix<double, 6, 1> angle;
  for (int e = 0; e < 6; ++e) {
    // The faces containing edge (i, j) are those opposite the two other vertices k, l.
    int k = -1, l = -1;
    for (int v = 0; v < 4; ++v)
      if (v != kTetEdges[e][0] && v != kTetEdges[e][1]) (k < 0 ? k : l) = v;
    // Interior dihedral angle = pi - angle between the outward normals; atan2 stays
    // accurate near 0 and pi where acos does not.
    angle[e] = std::atan2(n[k].cross(n[l]).norm(), -n[k].dot(n[l]));
  }
  return angle;
}

Eigen::Matrix<double, Eigen::Dynamic, 6> dihedral_angles(const TetMesh& mesh) {
  Eigen::Matrix<double, Eigen::Dynamic, 6> angles(mesh.num_tets(), 6);
  for (int t = 0; t < mesh.num_tets(); ++t)
    angles.row(t) =
        tet_dihedral_angles(vertex(mesh, t, 0), vertex(mesh, t, 1), vertex(mesh, t, 2), vertex(mesh, t, 3))
            .transpose();
  return angles;
}

Eigen::VectorXd vertex_masses(const TetMesh& mesh) {
  const Eigen::VectorXd vol = tet_volumes(mesh);
  Eigen::VectorXd mass = Eigen::VectorXd::Zero(mesh.num_vertices());
  for (int t = 0; t < mesh.num_tets(); ++t)
    for (int k = 0; k < 4; ++k) mass[mesh.T(t, k)] += 0.25 * vol[t];
  return mass;
}

double total_volume(const TetMesh& mesh) { return tet_volumes(mesh).sum(); }

Eigen::Vector3d volume_centroid(const TetMesh& mesh) {
  const Eigen::VectorXd vol = tet_volumes(mesh);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int t = 0; t < mesh.num_tets(); ++t) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int k = 0; k < 4; ++k) c += vertex(mesh, t, k);
    sum += vol[t] * 0.25 * c;
  }
  return sum / vol.sum();
}

}  // namespace ballmap
