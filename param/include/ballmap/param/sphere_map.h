// SPDX-License-Identifier: GPL-3.0-or-later
// Maps of a genus-0 closed surface onto the unit sphere: the paper's spherical harmonic map
// (Alg. 1, §4.1, and a fast fold-free conformal version) and the progressive default.
#pragma once

#include <string>
#include <vector>

#include "ballmap/core/boundary.h"
#include "ballmap/core/tet_mesh.h"

namespace ballmap {

enum class SphereMethod {
  Progressive,  // default: Praun–Hoppe progressive embedding, symmetric Dirichlet relaxation: no squeezed parts
  Conformal,    // the harmonic map of Alg. 1 by the linear conformal map of the punctured sphere + polish
  Diffusion,    // Alg. 1 as written: Gauss map start, tangential Laplacian steps, mass-centre normalization
};

struct SphereMapOptions {
  SphereMethod method = SphereMethod::Progressive;
  double step = 0;             // Alg. 1 step length δ; 0: chosen from the Laplacian's scale
  double energy_tolerance = 1e-9;  // Alg. 1 ε: stop when the harmonic energy changes less (relative)
  int max_iterations = 20000;  // Alg. 1 iterations for Diffusion
  int polish_iterations = 200;  // at most this many Alg. 1 steps polish the Conformal map
};

struct SphereMapResult {
  RowMatrixX3d X;              // #surface vertices by 3, unit vectors, rows in surface vertex order
  std::string method;          // "progressive", "conformal" or "diffusion"
  int iterations = 0;          // accepted Alg. 1 iterations (the polish's, for Conformal; 0 for Progressive)
  std::vector<double> energies;  // eq. 2 after each accepted iteration
  double harmonic_energy = 0;  // eq. 2 with the cotangent weights of eq. 4 (8π for a conformal map)
  int folded_triangles = 0;    // triangles whose image is oriented inward (exact predicate)
  double seconds = 0;
};

// Maps the closed genus-0 surface onto S², with the mass centre of the image at the origin.
// Throws std::invalid_argument if the surface is not a closed genus-0 triangle mesh.
SphereMapResult sphere_map(const SurfaceMesh& surface, const SphereMapOptions& options = {});

}  // namespace ballmap
