// SPDX-License-Identifier: GPL-3.0-or-later
// Point location in a tet mesh of the unit ball by a uniform bucket grid, with barycentric
// coordinates; the radial pull of the unit ball onto the polyhedral ball (for the gap between them).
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

  // The radial pull of the unit ball onto the mesh's polyhedron, for a ball mesh whose boundary
  // vertices lie on the unit sphere and whose boundary is star-shaped about the origin (no folded
  // triangle): x = ρω goes to ρ(1 + (r(ω) - 1) β(ρ)) ω, r(ω) the radius of the polyhedron in
  // direction ω (its boundary triangle hit by the ray), β = clamp((ρ - 1 + w)/w, 0, 1) a ramp over
  // the outer layer of width w = min(1, max(0.1, 4g)), g = 1 - min r the widest gap; β ≡ 1 if
  // g >= 1/2. The sphere goes onto the polyhedron's surface, points deeper than w stay put, and
  // the radius is increasing along every ray (d/dρ >= 1 - g(1 + 1/w) > 0), so composing with the
  // mesh's piecewise linear map gives a bijection of the whole ball with no extrapolation.
  // in_gap (optional, #X): 1 for the points beyond the polyhedron (ρ > r(ω)). TBB-parallel.
  // Throws std::invalid_argument if a point lies outside the closed unit ball (beyond 1 + 1e-9) or
  // no boundary triangle is hit (a boundary that is not star-shaped).
  RowMatrixX3d pull_onto_polyhedron(const RowMatrixX3d& X, std::vector<char>* in_gap = nullptr) const;

  const TetMesh& mesh() const { return mesh_; }

 private:
  struct Hit {
    int tet;
    Eigen::Vector4d bary;
    bool outside;
  };
  Hit locate_one(const Eigen::Vector3d& x) const;
  double polyhedron_radius(const Eigen::Vector3d& direction) const;  // r(ω), ω a unit vector
  Eigen::Vector3i cell_of(const Eigen::Vector3d& x) const;
  int cell_index(int i, int j, int k) const { return i + cells_ * (j + cells_ * k); }

  TetMesh mesh_;
  int cells_;
  Eigen::Vector3d lo_;
  double h_;
  std::vector<int> tet_offset_, tet_list_;  // CSR: tets whose bounding box meets each cell
  std::vector<int> tri_offset_, tri_list_;  // CSR: boundary triangles whose bounding box meets each cell
  std::vector<int> tri_tet_, tri_local_;    // per boundary triangle: its tet, and the opposite vertex slot
  double gap_ = 0;                          // g of pull_onto_polyhedron
  double layer_ = 1;                        // w of pull_onto_polyhedron (0: β ≡ 1)
};

// Interpolates vertex values at located points: values #V by k, result #X by k.
Eigen::MatrixXd barycentric_interpolate(const RowMatrixX4i& T, const BallLocation& loc, const Eigen::MatrixXd& values);

}  // namespace ballmap
