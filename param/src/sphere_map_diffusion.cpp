// SPDX-License-Identifier: GPL-3.0-or-later
// Alg. 1 of the paper (§4.1): Gauss map start, tangential Laplacian steps, recentring.
#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Geometry>

#include "ballmap/core/orientation.h"
#include "mobius_centering.h"
#include "sphere_map_methods.h"

namespace ballmap::sphere {

RowMatrixX3d gauss_map(const RowMatrixX3d& V, const RowMatrixX3i& F) {
  RowMatrixX3d N = RowMatrixX3d::Zero(V.rows(), 3);
  for (int f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    // (b - a) × (c - a) = 2 a_uvw n_uvw: the area-weighted face normal up to the common factor 2.
    const Eigen::RowVector3d weighted_normal = (b - a).cross(c - a).transpose();
    for (int i = 0; i < 3; ++i) N.row(F(f, i)) += weighted_normal;
  }
  N.rowwise().normalize();
  return N;
}

double stable_step(const SurfaceOperator& op) { return 0.5 / op.max_weighted_degree; }

namespace {

// A map with its Laplacian (eq. 5) and energy (eq. 2), so each iteration multiplies by K once.
struct Evaluated {
  RowMatrixX3d X, laplacian;
  double energy = 0;
};

Evaluated evaluated(const SurfaceOperator& op, RowMatrixX3d X) {
  Evaluated e{std::move(X), {}, 0};
  e.laplacian = op.K * e.X;
  e.energy = harmonic_energy(e.X, e.laplacian);
  return e;
}

// Alg. 1 steps 2 and 3. With the paper's sign convention Δ_PL f(u) = Σ k_uv (f(v) - f(u))
// (eq. 3), ∂E/∂f(u) = -Δ_PL f(u), so the energy decreases along +Δf^∥; the update printed in
// Alg. 1, f ← f - δ Δf^∥, would climb it. We step f ← f + δ Δf^∥ (projected gradient descent).
Evaluated diffusion_step(const SurfaceOperator& op, const Evaluated& e, double step) {
  RowMatrixX3d Y = e.X + step * tangential_part(e.laplacian, e.X);
  recentre(Y, op.mass);
  return evaluated(op, std::move(Y));
}

bool converged(double before, double after, double tolerance) {
  return std::abs(before - after) < tolerance * std::abs(after);
}

}  // namespace

SphereIterate spherical_diffusion(const SurfaceOperator& op, RowMatrixX3d X, double step,
                                  double tolerance, int max_iterations) {
  SphereIterate it;
  Evaluated e = evaluated(op, std::move(X));
  while (it.iterations < max_iterations) {
    Evaluated next = diffusion_step(op, e, step);
    ++it.iterations;
    it.energies.push_back(next.energy);
    const bool done = converged(e.energy, next.energy, tolerance);
    e = std::move(next);
    if (done) break;
  }
  it.X = std::move(e.X);
  return it;
}

SphereIterate fold_free_polish(const SurfaceOperator& op, RowMatrixX3d X, double step,
                               double tolerance, int max_iterations) {
  // Steps are taken in blocks, and the exact fold count (the costly part) is taken once per
  // block: a block is accepted whole if each of its steps lowers the energy and its end
  // folds nothing, else it is dropped and δ halved.
  constexpr int kBlock = 10;
  constexpr int kMaxRejections = 4;
  SphereIterate it;
  Evaluated e = evaluated(op, std::move(X));
  int rejections = 0;
  bool done = false;
  while (!done && it.iterations < max_iterations && rejections < kMaxRejections) {
    const int length = std::min(kBlock, max_iterations - it.iterations);
    std::vector<double> energies;
    Evaluated next = e;
    bool descending = true;
    for (int k = 0; k < length && descending && !done; ++k) {
      Evaluated stepped = diffusion_step(op, next, step);
      descending = stepped.energy < next.energy;
      done = converged(next.energy, stepped.energy, tolerance);
      energies.push_back(stepped.energy);
      next = std::move(stepped);
    }
    if (!descending || !folded_faces(op.F, next.X).empty()) {
      step /= 2;
      ++rejections;
      done = false;
      continue;
    }
    rejections = 0;
    it.iterations += static_cast<int>(energies.size());
    it.energies.insert(it.energies.end(), energies.begin(), energies.end());
    e = std::move(next);
  }
  it.X = std::move(e.X);
  return it;
}

}  // namespace ballmap::sphere
