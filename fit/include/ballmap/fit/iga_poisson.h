// SPDX-License-Identifier: GPL-3.0-or-later
// Isoparametric Galerkin solution of −Δu = f with Dirichlet data on a Multipatch (C0 B-spline
// space, Gauss quadrature), its L2/H1 errors, and the h-refinement convergence check (iga-check).
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "ballmap/core/multipatch.h"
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
  std::string solver;            // of the free coefficients: "cholmod" or "pcg"
  int cg_iterations = 0;         // pcg: iterations to the tolerance (cholmod: 0)
  double residual = 0;           // ‖F − K u_I‖ / ‖F‖ of the free system as solved
};

// Solves −Δu = f on the physical domain of mp with u = g on mp.boundary in the isoparametric C0
// space of mp's patches (number_dofs). The boundary coefficients are the L2 projection of g onto
// the trace space (mass matrix on the boundary sides with surface measure, (p+1)² Gauss points per
// face element, Cholesky); the free ones solve the Galerkin system ∫∇φ_i·∇φ_j = ∫f φ_i − (boundary
// lift) with (p+1)³ Gauss points per element and |det J| as the measure, by a sparse Cholesky
// (CHOLMOD). Element matrices are computed in parallel; elements are summed colour by colour
// (element index mod p_d+1 per direction: elements of one colour share no function), so the
// result does not depend on the thread count. Throws std::invalid_argument if mp has no patch or no boundary
// side, std::runtime_error if a factorization fails (e.g. a degenerate geometry).
PoissonSolution solve_poisson(const Multipatch& mp, const ScalarField& f, const ScalarField& g);

// The free-coefficient solver of PoissonHierarchy: a sparse Cholesky factorization (CHOLMOD) on
// the first level and on every level with at most direct_max_free free functions; above that,
// conjugate gradients preconditioned by one multigrid V-cycle (see PoissonHierarchy::solve),
// stopped at ‖F − K u_I‖ <= cg_tolerance·‖F‖ (1e-12: the coefficients then agree with
// CHOLMOD's to 1e-9 relative, tested; the errors of an 8-element fit's level 1 to 5 digits).
struct PoissonSolverOptions {
  // CHOLMOD on the 36k free functions of an 8-element p=3 fit's level 1 takes 25–40 s and 1.2 GB,
  // PCG 4–7 s and 0.4 GB; CHOLMOD is faster only on a few thousand.
  int direct_max_free = 20000;
  double cg_tolerance = 1e-12;
  int cg_max_iterations = 1000;  // std::runtime_error beyond (a folded fit; valid fits need a few hundred)
  int smoothing_steps = 1;      // Gauss–Seidel sweeps before and after the coarse correction
};

// Solves −Δu = f with u = g on a sequence of geometries, each one (after the first) the previous
// one refined uniformly once (refine_uniform on every patch), reusing the coarser levels: the
// multigrid hierarchy of the PCG levels, and the coarser solution as the initial guess.
class PoissonHierarchy {
 public:
  PoissonHierarchy(ScalarField f, ScalarField g, PoissonSolverOptions options = {});
  ~PoissonHierarchy();
  PoissonHierarchy(const PoissonHierarchy&) = delete;
  PoissonHierarchy& operator=(const PoissonHierarchy&) = delete;

  // The discrete problem is that of solve_poisson. A CHOLMOD level keeps its factorization and
  // drops all coarser levels. A PCG level keeps its free stiffness matrix and the prolongation P
  // from the previous level's free functions (multipatch_prolongation, free rows and columns);
  // its preconditioner is the V-cycle over the levels down to the last CHOLMOD one: forward
  // Gauss–Seidel, the residual restricted by Pᵀ and corrected with the coarser level's own
  // stiffness matrix (its V-cycle, or the factorization; PᵀKP up to quadrature, the geometry being
  // the same) prolongated by P, backward Gauss–Seidel: symmetric positive definite. Matrix–vector
  // products run in parallel by rows, Gauss–Seidel sequentially, dot products serially: the
  // iterates do not depend on the thread count. CG starts from the
  // previous level's solution prolongated (nested iteration). Throws std::invalid_argument as
  // solve_poisson, or if a PCG level is not the previous geometry refined uniformly once;
  // std::runtime_error if a factorization fails or CG does not reach the tolerance.
  PoissonSolution solve(const Multipatch& mp);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// u_h at the parameter point uvw of patch `patch`.
double evaluate(const Multipatch& mp, const PoissonSolution& s, int patch, const Eigen::Vector3d& uvw);

struct PoissonErrors {
  double l2 = 0, h1 = 0;          // ‖u − u_h‖_L2, |u − u_h|_H1
  double l2_norm = 0, h1_norm = 0;  // ‖u‖_L2, |u|_H1
  double l2_rel() const { return l2 / l2_norm; }
  double h1_rel() const { return h1 / h1_norm; }
};

// By Gauss quadrature with p_max+2 points per direction and element (higher than the assembly's),
// elements in parallel, summed in element order.
PoissonErrors poisson_errors(const Multipatch& mp, const PoissonSolution& s, const ManufacturedSolution& exact);

struct IgaCheck {
  std::vector<int> elements;  // per level: elements over all patches
  std::vector<int> dofs;      // per level: global functions
  std::vector<double> l2_errors, h1_errors;  // per level, relative: ‖u − u_h‖/‖u‖, |u − u_h|₁/|u|₁
  std::vector<double> l2_rates, h1_rates;    // levels−1: log2(e_k / e_{k+1})
  std::vector<double> level_seconds;         // per level: refinement, solve and errors
  std::vector<std::string> solvers;          // per level: PoissonSolution::solver ("cholmod", "pcg")
  std::vector<int> cg_iterations;            // per level: PoissonSolution::cg_iterations (0: cholmod)
  double seconds = 0;
};

// Solves the manufactured problem (g = u) on the geometry refined uniformly 0..levels−1 times
// (refine_uniform on every patch: the geometry stays the same, so the optimal isoparametric rates
// p+1 in L2 and p in H1 apply). The two-argument form uses exp_sine_solution() rescaled to the
// control points' bounding box (x̂ = (x − center)/(half its longest side): about the identity on
// the spline unit ball), so the check means the same on a model of any size and position. The
// levels are solved by one PoissonHierarchy with `options` (CHOLMOD on the small levels, PCG with
// a multigrid V-cycle on the large ones). Throws std::invalid_argument if levels < 1.
IgaCheck iga_check(const Multipatch& geometry, int levels);
// The functions on iga_check's finest level (levels - 1 uniform refinements, each halving every
// element), summed over the patches: the measure of its size (its memory is ~6 KB per function).
double iga_finest_functions(const Multipatch& geometry, int levels);
IgaCheck iga_check(const Multipatch& geometry, int levels, const ManufacturedSolution& exact,
                   const PoissonSolverOptions& options = {});

}  // namespace ballmap
