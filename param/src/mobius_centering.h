// SPDX-License-Identifier: GPL-3.0-or-later
// Removing the Möbius ambiguity of a map onto S²: the mass centre of the image (Alg. 1 step 3),
// the paper's recentring, and an exact Möbius centering (Baden–Crane–Kazhdan 2018).
#pragma once

#include <Eigen/Core>

#include "ballmap/core/tet_mesh.h"

namespace ballmap::sphere {

// c = Σ_u a_u f(u) / Σ_u a_u (Alg. 1 step 3). X #V by 3, mass #V.
Eigen::Vector3d mass_centre(const RowMatrixX3d& X, const Eigen::VectorXd& mass);

// Alg. 1 step 3 as written: f(u) ← (f(u) - c) / |f(u) - c|. Returns |c|.
double recentre(RowMatrixX3d& X, const Eigen::VectorXd& mass);

// The Möbius transformation of S² that takes the point c of the open unit ball to the origin
// (a hyperbolic translation of the Poincaré ball), on a unit vector x:
// φ_c(x) = (1 - |c|²)(x - c)/|x - c|² - c, renormalized to unit length.
Eigen::Vector3d mobius_translate(const Eigen::Vector3d& x, const Eigen::Vector3d& c);

// Applies Möbius transformations φ_c until the mass centre is within `tolerance` of the origin,
// each c a damped Newton step for mass_centre(φ_c(X)) = 0: c = ½ (I - M)⁻¹ μ with μ the mass
// centre and M = Σ a_u x_u x_uᵀ / Σ a_u (the linearization φ_c(x) ≈ x - 2c + 2 x xᵀ c), halved
// while it does not shrink |μ| (Baden, Crane, Kazhdan 2018, "Möbius registration").
// Unlike recentre(), every φ_c is conformal on S², so it changes no angle of the map.
// Returns the number of transformations applied.
int mobius_centering(RowMatrixX3d& X, const Eigen::VectorXd& mass, double tolerance = 1e-12,
                     int max_steps = 200);

}  // namespace ballmap::sphere
