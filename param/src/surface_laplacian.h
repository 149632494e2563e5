// SPDX-License-Identifier: GPL-3.0-or-later
// The discrete Laplace–Beltrami operator of a closed triangle surface (§3.1): cotangent
// edge weights (eq. 4), Δ_PL (eq. 3, 5), its tangential part on S² (eq. 6–7), energy (eq. 2).
#pragma once

#include <Eigen/SparseCore>

#include "ballmap/core/boundary.h"
#include "ballmap/core/tet_mesh.h"

namespace ballmap::sphere {

// A closed genus-0 surface as arrays, with the operators every sphere-map method needs.
struct SurfaceOperator {
  RowMatrixX3d V;                 // #V by 3 vertex positions
  RowMatrixX3i F;                 // #F by 3 outward-oriented triangles
  Eigen::SparseMatrix<double> K;  // #V by #V: K_uv = k_uv of eq. 4, K_uu = -Σ_v k_uv, so Δ_PL f = K f
  Eigen::VectorXd mass;           // #V: a_u = (1/3) Σ a_uvw, Alg. 1 step 3
  double max_weighted_degree = 0; // max_u Σ_v |k_uv|, the scale of K's spectrum (Gershgorin)
};

// Validates `surface` (every halfedge has a twin, connected, V - E + F = 2, no zero-area
// triangle) and builds its operators. Throws std::invalid_argument naming the fault.
SurfaceOperator surface_operator(const SurfaceMesh& surface);

// Cotangent weights of eq. 4 as the matrix K above. V #V by 3, F #F by 3.
Eigen::SparseMatrix<double> surface_cotangent_laplacian(const RowMatrixX3d& V, const RowMatrixX3i& F);

// Harmonic energy of eq. 2, E(f) = ½ Σ_{u,v} k_uv |f(u) - f(v)|² = -½ tr(fᵀ K f). f #V by 3.
double harmonic_energy(const Eigen::SparseMatrix<double>& K, const RowMatrixX3d& f);

// The same from Δ_PL f = K f (eq. 5) already computed: -½ Σ_u ⟨f(u), Δf(u)⟩.
double harmonic_energy(const RowMatrixX3d& f, const RowMatrixX3d& laplacian);

// Δ_PL f^∥ (eq. 6–7) for f on the unit sphere, from Δ_PL f: row u is Δf(u) - ⟨Δf(u), f(u)⟩ f(u).
RowMatrixX3d tangential_part(const RowMatrixX3d& laplacian, const RowMatrixX3d& f);

}  // namespace ballmap::sphere
