// SPDX-License-Identifier: GPL-3.0-or-later
// The prolongation of uniform h-refinement: the fine-space coefficients of every coarse B-spline
// function, per direction (knot insertion on the identity) and for a C0 multipatch space.
#pragma once

#include <Eigen/SparseCore>

#include "ballmap/core/bspline_basis.h"
#include "ballmap/core/multipatch.h"
#include "ballmap/fit/multipatch_dofs.h"

namespace ballmap {

// The count_fine by count_coarse matrix R of TensorVolume::refine_uniform's midpoint insertion
// on `coarse`: N_j^coarse = Σ_i R_ij N_i^fine, so R·c are the fine coefficients of Σ c_j N_j^coarse.
// Column j holds the (at most p+2) fine coefficients of N_j^coarse.
Eigen::SparseMatrix<double> uniform_refinement_matrix(const BSplineBasis& coarse);

// fine_dofs.count by coarse_dofs.count: row g holds the coefficients of global fine function g in
// the expansion of every global coarse function, i.e. P·c are the fine coefficients of the coarse
// function with coefficients c. Per patch the rows are those of R_w ⊗ R_v ⊗ R_u (u fastest) mapped
// to global indices; a fine function shared by several patches gets the row of its first patch
// (the others agree: an interface's fine coefficients depend only on its coarse ones). Throws
// std::invalid_argument unless every patch of `fine` has the bases of the same patch of `coarse`
// refined uniformly once (same degree, the knots plus every span's midpoint).
Eigen::SparseMatrix<double, Eigen::RowMajor> multipatch_prolongation(const Multipatch& coarse, const MultipatchDofs& coarse_dofs,
                                                                     const Multipatch& fine, const MultipatchDofs& fine_dofs);

}  // namespace ballmap
