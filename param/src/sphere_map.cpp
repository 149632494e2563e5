// SPDX-License-Identifier: GPL-3.0-or-later
// sphere_map(): validation, the choice of method, the final exact fold count.
//
// The default is SphereMethod::Progressive: a harmonic (conformal) map of a protrusion of length L
// and radius r shrinks it by a factor like e^(-c L/r), below the spacing of doubles on long thin
// parts, which no later stage can undo; the progressive embedding keeps every triangle's share of
// S² within a bounded factor of its share of the surface (sphere_map_progressive.cpp).
// The paper's Alg. 1 is an explicit scheme: its stable
// step is δ ~ 1/max_u Σ_v k_uv, so it needs thousands of iterations (growing with the square of
// the mesh's diameter in edges) to reach the harmonic map, and it starts from the Gauss map,
// which folds wherever the surface is not convex; nothing in the diffusion guarantees those
// folds are undone. For a genus-0 surface the harmonic map to S² is conformal, and the linear
// conformal map of the punctured sphere reaches it with one sparse Cholesky solve; Möbius
// centering then fixes the mass centre exactly without breaking conformality, a few Alg. 1
// steps (kept only when they lower eq. 2 and fold nothing) polish the discrete energy, and a
// positive-weight Tutte embedding is the fallback that cannot fold in the plane.
#include "ballmap/param/sphere_map.h"

#include <chrono>

#include "ballmap/core/orientation.h"
#include "mobius_centering.h"
#include "sphere_map_methods.h"
#include "surface_laplacian.h"

namespace ballmap {

namespace {

sphere::SphereIterate conformal(const sphere::SurfaceOperator& op, double step, const SphereMapOptions& options) {
  RowMatrixX3d X = sphere::punctured_conformal_map(op);
  sphere::SphereIterate it;
  if (folded_faces(op.F, X).empty()) {
    it = sphere::fold_free_polish(op, std::move(X), step, options.energy_tolerance, options.polish_iterations);
  } else {
    it.X = std::move(X);
  }
  sphere::mobius_centering(it.X, op.mass);
  return it;
}

}  // namespace

SphereMapResult sphere_map(const SurfaceMesh& surface, const SphereMapOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const sphere::SurfaceOperator op = sphere::surface_operator(surface);
  const double step = options.step > 0 ? options.step : sphere::stable_step(op);
  SphereMapResult result;
  sphere::SphereIterate it;
  if (options.method == SphereMethod::Diffusion) {
    it = sphere::spherical_diffusion(op, sphere::gauss_map(op.V, op.F), step, options.energy_tolerance,
                                     options.max_iterations);
    result.method = "diffusion";
  } else if (options.method == SphereMethod::Progressive) {
    it.X = sphere::progressive_sphere_map(op);
    result.method = "progressive";
  } else {
    it = conformal(op, step, options);
    result.method = "conformal";
  }
  result.X = std::move(it.X);
  result.iterations = it.iterations;
  result.energies = std::move(it.energies);
  result.harmonic_energy = sphere::harmonic_energy(op.K, result.X);
  result.folded_triangles = static_cast<int>(folded_faces(op.F, result.X).size());
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace ballmap
