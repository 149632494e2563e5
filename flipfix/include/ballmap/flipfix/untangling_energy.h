// SPDX-License-Identifier: GPL-3.0-or-later
// The regularized untangling energy of Garanzha et al., "Foldover-free maps in 50 lines of
// code" (ACM TOG 2021), over one repair region, with a barrier on the sphere's triangles.
#pragma once

#include <vector>

#include <Eigen/StdVector>

#include "ballmap/core/foldover_free.h"  // chi, foldover_free_energy
#include "ballmap/flipfix/region.h"

namespace ballmap {

// E_ε(x) = Σ_tets v_t [(1-θ) tr(JᵀJ) / χ(det J, ε)^{2/3} + θ (det²J + 1) / χ(det J, ε)]
//        + Σ_triangles w θ (d² + 1) / χ(d, ε),   d = det(a, b, c) / face_det_scale,
// (Garanzha et al.'s shape and volume terms in 3D, weighted by the target volumes) where J = X G is the Jacobian
// of the tet's affine map from its reference (the source tet scaled to its target volume
// v_t), so det J = image volume / target volume, and d is the triangle's cone volume
// relative to its target. With ε = 0 this is the unregularized energy: +∞ (or NaN) unless every
// det is positive. x: 3 num_free free vertex coordinates of region.
class UntanglingEnergy {
 public:
  UntanglingEnergy(const RegionGeometry& region, double theta, double eps);

  int num_parameters() const { return 3 * region_.num_free; }

  // E_ε(x); with gradient non-null also dE/dx (3 num_free, overwritten).
  double evaluate(const double* x, double* gradient) const;

  // Smallest det J over the region's tets, smallest det J - det_floor (the margin to a good
  // tet) and smallest d over its triangles (+inf if none).
  struct MinDet {
    double tet, margin, face;
  };
  MinDet min_det(const double* x) const;

  // The tets and triangles evaluated so far (by evaluate and min_det): the work of this energy, a
  // measure of time that does not depend on the machine.
  long work() const { return work_; }

 private:
  Eigen::Vector3d position(const double* x, int local) const;

  const RegionGeometry& region_;
  double theta_, eps_;
  mutable long work_ = 0;
  // The tet corners at each free vertex, in tet order (t * 4 + i for corner i of tet t): free vertex
  // j has corner_[corner_offset_[j] .. corner_offset_[j + 1]).
  std::vector<int> corner_offset_, corner_;
  // Per-tet scratch, computed in parallel and then summed in order: the energies (evaluate), the
  // det J (min_det); and the gradients dE/dX (evaluate).
  mutable std::vector<double> tet_value_;
  mutable std::vector<Eigen::Matrix<double, 3, 4>, Eigen::aligned_allocator<Eigen::Matrix<double, 3, 4>>> tet_gradient_;
};

}  // namespace ballmap
