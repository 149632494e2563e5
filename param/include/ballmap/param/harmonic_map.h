// SPDX-License-Identifier: GPL-3.0-or-later
// Volumetric harmonic map onto the unit ball (Alg. 2, §4.2): the 3-D cotangent Laplacian
// (eq. 9) and its Dirichlet problem with the sphere map as the boundary condition (eq. 25).
#pragma once

#include <vector>

#include <Eigen/SparseCore>

#include "ballmap/core/tet_mesh.h"

namespace ballmap {

// The symmetric matrix of edge weights k_uv of eq. 9, as the FEM stiffness matrix of linear
// elements, L_uv = ∫ ∇φ_u·∇φ_v: off-diagonal -k_uv, k_uv = (1/6) Σ_{tets ∋ uv} l_wt cot θ_wt
// (wt the opposite edge, θ_wt its dihedral angle); diagonal Σ_v k_uv. #V by #V.
// The factor is 1/6, not the paper's 1/12: with 1/6, fᵀ L f = Σ_edges k_uv (f_u - f_v)² is the
// Dirichlet energy ∫|∇f|² of the piecewise linear f (the paper's 1/12 gives half of it; the
// harmonic map, the solution of L f = 0, is the same). Its rows sum to zero, and for a linear
// function f, (L f)(u) = 0 at every interior vertex u. The weights depend only on the shape
// of each tet, not on its orientation.
// Throws InputError naming the tet if a tet has zero volume (its weights are undefined).
Eigen::SparseMatrix<double> cotangent_laplacian(const TetMesh& mesh);

struct HarmonicMapResult {
  RowMatrixX3d X;         // #V by 3 image in the unit ball
  int inverted_tets = 0;  // tets whose image has non-positive orientation (exact predicate)
  double assembly_seconds = 0;  // cotangent Laplacian and its interior/boundary blocks
  double solve_seconds = 0;     // Cholesky factorization and the three solves
  double seconds = 0;           // total, with the inverted-tet count
};

// Solves Δ f = 0 at interior vertices with f = boundary_positions on boundary_vertices
// (eq. 25) by one sparse Cholesky factorization (CHOLMOD supernodal) of the interior block
// L_II, for all three coordinates: L_II X_I = -L_IB X_B.
// boundary_vertices: #B distinct mesh vertex indices; boundary_positions: #B by 3.
// Every connected component of the mesh needs a boundary vertex and every vertex a tet
// (else L_II is singular). Throws std::invalid_argument on mismatched sizes, out-of-range
// or repeated indices, std::runtime_error if the factorization fails.
HarmonicMapResult harmonic_map(const TetMesh& mesh, const std::vector<int>& boundary_vertices,
                               const RowMatrixX3d& boundary_positions);

}  // namespace ballmap
