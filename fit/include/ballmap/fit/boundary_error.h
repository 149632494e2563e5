// SPDX-License-Identifier: GPL-3.0-or-later
// Accuracy of a fitted spline volume's boundary: distances from samples of its boundary sides
// to the input surface (CGAL AABB tree), relative to the input's bounding-box diagonal.
#pragma once

#include <array>
#include <memory>
#include <vector>

#include "ballmap/core/tet_mesh.h"
#include "ballmap/core/multipatch.h"

namespace ballmap {

// Closest points on a triangle surface (F: #F by 3 rows of V, #V by 3), by a CGAL AABB tree built
// once. Throws std::invalid_argument if F is empty.
class SurfaceProjector {
 public:
  SurfaceProjector(const RowMatrixX3d& V, const RowMatrixX3i& F);
  ~SurfaceProjector();
  SurfaceProjector(const SurfaceProjector&) = delete;
  SurfaceProjector& operator=(const SurfaceProjector&) = delete;
  // For every x[i] (in parallel): the closest surface point and the unit normal of its triangle
  // (as F orients it).
  void project(const std::vector<Eigen::Vector3d>& x, std::vector<Eigen::Vector3d>& closest,
               std::vector<Eigen::Vector3d>& normal) const;
  // The squared distances from the points x to the surface (in parallel).
  std::vector<double> squared_distances(const std::vector<Eigen::Vector3d>& x) const;

 private:
  struct Tree;
  std::unique_ptr<Tree> tree_;
};

struct BoundaryError {
  long samples = 0;
  double max = 0, rms = 0;          // absolute distances
  double max_rel = 0, rms_rel = 0;  // over the bounding-box diagonal of V
  double diagonal = 0;
  // Where the max is: the first sample (in boundary-side order) at the largest distance.
  PatchSide max_side;
  Eigen::Vector3d max_uvw = Eigen::Vector3d::Zero(), max_point = Eigen::Vector3d::Zero();
};

// Samples every boundary side of mp (a PatchSide of mp.boundary) on a uniform grid of
// samples_per_element intervals per knot span and tangential direction, and measures each
// sample's distance to the triangles F (#F by 3 rows of V, #V by 3: the input surface). rms is
// over the samples with equal weights. Throws std::invalid_argument if mp has no boundary side,
// F is empty or samples_per_element < 1.
BoundaryError spline_boundary_error(const Multipatch& mp, const RowMatrixX3d& V, const RowMatrixX3i& F,
                                    int samples_per_element = 4);
// The same against a surface already in a projector (diagonal: its bounding-box diagonal), for
// repeated measurements.
BoundaryError spline_boundary_error(const Multipatch& mp, const SurfaceProjector& surface, double diagonal,
                                    int samples_per_element = 4);

// The largest distance to the surface on each boundary element: for every side of mp.boundary and
// every pair of knot spans [lo, hi] of its two tangential directions (increasing order), over the
// samples of spline_boundary_error in that box (its edges included).
struct BoundaryElementError {
  PatchSide side;
  std::array<int, 2> directions{};
  std::array<double, 2> lo{}, hi{};
  double max = 0;  // absolute
};
std::vector<BoundaryElementError> boundary_element_errors(const Multipatch& mp, const RowMatrixX3d& V,
                                                          const RowMatrixX3i& F, int samples_per_element = 4);

}  // namespace ballmap
