// SPDX-License-Identifier: GPL-3.0-or-later
// Point location in a tet mesh of the unit ball by a uniform bucket grid, with barycentric
// coordinates; points outside the polyhedron (e.g. between it and the sphere) go to its boundary.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "ballmap/core/tet_mesh.h"

namespace ballmap {

// Where each query point lies: a tet and barycentric coordinates in it, Σ_j bary(i,j) V.row(T(tet(i),j))
// being the point itself (inside) or its closest point on the mesh boundary (outside; then the
// coordinate of the tet vertex opposite the boundary triangle is 0).
struct BallLocation {
  Eigen::VectorXi tet;                            // #X
  Eigen::Matrix<double, Eigen::Dynamic, 4> bary;  // #X by 4, each row >= -1e-12 and summing to 1
  std::vector<char> outside;                      // #X: 1 if located on the boundary
  long num_outside = 0;
};

class BallLocator {
 public:
  // mesh: positively oriented tets (any bounding box; made for the ball's [-1,1]³). cells: grid
  // cells per axis over the mesh's bounding box, 0 for about 0.7·#T^(1/3). The mesh is copied.
  // Throws std::invalid_argument on an empty mesh.
  explicit BallLocator(const TetMesh& mesh, int cells = 0);

  // X: #X by 3. A point is inside a tet if its barycentric coordinates there are all >= -1e-12;
  // otherwise it is located at its closest point on the closest boundary triangle. TBB-parallel.
  BallLocation locate(const RowMatrixX3d& X) const;

  const TetMesh& mesh() const { return mesh_; }

 private:
  struct Hit {
    int tet;
    Eigen::Vector4d bary;
    bool outside;
  };
  Hit locate_one(const Eigen::Vector3d& x) const;
  Eigen::Vector3i cell_of(const Eigen::Vector3d& x) const;
  int cell_index(int i, int j, int k) const { return i + cells_ * (j + cells_ * k); }

  TetMesh mesh_;
  int cells_;
  Eigen::Vector3d lo_;
  double h_;
  std::vector<int> tet_offset_, tet_list_;  // CSR: tets whose bounding box meets each cell
  std::vector<int> tri_offset_, tri_list_;  // CSR: boundary triangles whose bounding box meets each cell
  std::vector<int> tri_tet_, tri_local_;    // per boundary triangle: its tet, and the opposite vertex slot
};

// Continues the located boundary tet's affine map beyond its boundary triangle: the points of X
// (the queries of loc) located outside get their affine coordinates in loc.tet (summing to 1,
// reproducing the point, the opposite vertex's one negative) instead of the closest point's.
// Interpolating with them extends the piecewise linear map smoothly into the gap between the
// polyhedron and the sphere, where clamping to the boundary would flatten it (det J -> 0).
void extrapolate_outside(const TetMesh& mesh, const RowMatrixX3d& X, BallLocation& loc);

// Interpolates vertex values at located points: values #V by k, result #X by k.
Eigen::MatrixXd barycentric_interpolate(const RowMatrixX4i& T, const BallLocation& loc, const Eigen::MatrixXd& values);

}  // namespace ballmap
