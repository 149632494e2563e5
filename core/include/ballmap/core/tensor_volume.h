// SPDX-License-Identifier: GPL-3.0-or-later
// TensorVolume: a trivariate tensor-product B-spline volume in R³, its point and Jacobian at
// (u,v,w), and knot insertion / uniform h-refinement per parametric direction.
#pragma once

#include <array>
#include <functional>
#include <vector>

#include <Eigen/Core>

#include "ballmap/core/bspline_basis.h"

namespace ballmap {

// x(u,v,w) = Σ_ijk N_i(u) M_j(v) L_k(w) P_ijk with the bases of directions u (0), v (1), w (2).
// Control point P_ijk is row i + n_u·(j + n_v·k) of `control` (u fastest, then v, then w: the
// order of G+Smo's coefs), with n_d = bases[d].count().
struct TensorVolume {
  std::array<BSplineBasis, 3> bases;
  Eigen::Matrix<double, Eigen::Dynamic, 3> control;

  // Throws std::invalid_argument if control has not n_u·n_v·n_w rows.
  TensorVolume(std::array<BSplineBasis, 3> bases, Eigen::Matrix<double, Eigen::Dynamic, 3> control);

  int count(int direction) const { return bases[direction].count(); }
  int index(int i, int j, int k) const { return i + count(0) * (j + count(1) * k); }

  Eigen::Vector3d point(const Eigen::Vector3d& uvw) const;
  // The Jacobian matrix ∂x/∂(u,v,w): column d is ∂x/∂(direction d). Optionally the point too.
  Eigen::Matrix3d jacobian(const Eigen::Vector3d& uvw, Eigen::Vector3d* point = nullptr) const;

  // The Jacobian at every point of the tensor grid grid[0] × grid[1] × grid[2] (parameters in the
  // domain, any order), by sum factorization over the control net (one pass per direction instead
  // of (p+1)³ terms per point): f(i, j, k, J) for every node triple, i fastest, then j, then k.
  // Memory: about grid[0].size() × grid[1].size() × count(2) vectors. Throws what span throws.
  void for_each_grid_jacobian(const std::array<std::vector<double>, 3>& grid,
                              const std::function<void(int, int, int, const Eigen::Matrix3d&)>& f) const;

  // Inserts knot t once in `direction` (see BSplineBasis::insert_knot); the geometry is unchanged.
  void insert_knot(int direction, double t);
  // Halves every element of `direction` (inserts the midpoint of every non-empty knot span).
  void refine_uniform(int direction);
  // Halves every element in all three directions.
  void refine_uniform();
};

}  // namespace ballmap
