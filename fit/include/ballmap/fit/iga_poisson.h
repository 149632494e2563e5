// SPDX-License-Identifier: GPL-3.0-or-later
// Isoparametric Galerkin solution of −Δu = f with Dirichlet data on a Multipatch (C0 B-spline
// space, Gauss quadrature), its L2/H1 errors, and the h-refinement convergence check (iga-check).
#pragma once

#include <functional>
#include <vector>

#include <Eigen/Core>

#include "ballmap/fit/multipatch.h"
#include "ballmap/fit/multipatch_dofs.h"

namespace ballmap {

using ScalarField = std::function<double(const Eigen::Vector3d&)>;

// A manufactured solution: u, its gradient and f = −Δu, all at physical points.
struct ManufacturedSolution {
  ScalarField u;
  std::function<Eigen::Vector3d(const Eigen::Vector3d&)> gradient;
  ScalarField f;
};

// u = sin(πx)·sin(πy)·sin(πz), f = 3π²u.
ManufacturedSolution sine_solution();
// u = e^x·sin(y + z), f = u: smoother on the unit ball, so the rates are asymptotic sooner.
ManufacturedSolution exp_sine_solution();
// m in the coordinates x̂ = (x − center)/scale: û(x) = u(x̂), ∇û = ∇u(x̂)/scale, f̂ = f(x̂)/scale².
ManufacturedSolution rescaled(const ManufacturedSolution& m, const Eigen::Vector3d& center, double scale);

struct PoissonSolution {
  MultipatchDofs dofs;
  Eigen::VectorXd coefficients;  // dofs.count: the coefficient of every global basis function
  int boundary_dofs = 0;         // functions fixed by the Dirichlet projection
};

// Solves −Δu = f on the physical domain of mp with u = g on mp.boundary in the isoparametric C0
// space of mp's patches (number_dofs). The boundary coefficients are the L2 projection of g onto
// the trace space (mass matrix on the boundary sides with surface measure, (p+1)² Gauss points per
// face element, Cholesky); the free ones solve the Galerkin system ∫∇φ_i·∇φ_j = ∫f φ_i − (boundary
// lift) with (p+1)³ Gauss points per element and |det J| as the measure, by a sparse Cholesky
// (CHOLMOD). Element matrices are computed in parallel and summed in a fixed order (the result does
// not depend on the thread count). Throws std::invalid_argument if mp has no patch or no boundary
// side, std::runtime_error if a factorization fails (e.g. a degenerate geometry).
PoissonSolution solve_poisson(const Multipatch& mp, const ScalarField& f, const ScalarField& g);

// u_h at the parameter point uvw of patch `patch`.
double evaluate(const Multipatch& mp, const PoissonSolution& s, int patch, const Eigen::Vector3d& uvw);

struct PoissonErrors {
  double l2 = 0, h1 = 0;          // ‖u − u_h‖_L2, |u − u_h|_H1
  double l2_norm = 0, h1_norm = 0;  // ‖u‖_L2, |u|_H1
  double l2_rel() const { return l2 / l2_norm; }
  double h1_rel() const { return h1 / h1_norm; }
};

// By Gauss quadrature with p_max+2 points per direction and element (higher than the assembly's).
PoissonErrors poisson_errors(const Multipatch& mp, const PoissonSolution& s, const ManufacturedSolution& exact);

struct IgaCheck {
  std::vector<int> elements;  // per level: elements over all patches
  std::vector<int> dofs;      // per level: global functions
  std::vector<double> l2_errors, h1_errors;  // per level, relative: ‖u − u_h‖/‖u‖, |u − u_h|₁/|u|₁
  std::vector<double> l2_rates, h1_rates;    // levels−1: log2(e_k / e_{k+1})
  std::vector<double> level_seconds;         // per level: refinement, solve and errors
  double seconds = 0;
};

// Solves the manufactured problem (g = u) on the geometry refined uniformly 0..levels−1 times
// (refine_uniform on every patch: the geometry stays the same, so the optimal isoparametric rates
// p+1 in L2 and p in H1 apply). The two-argument form uses exp_sine_solution() rescaled to the
// control points' bounding box (x̂ = (x − center)/(half its longest side): about the identity on
// the spline unit ball), so the check means the same on a model of any size and position. Throws std::invalid_argument if levels < 1.
IgaCheck iga_check(const Multipatch& geometry, int levels);
IgaCheck iga_check(const Multipatch& geometry, int levels, const ManufacturedSolution& exact);

}  // namespace ballmap
