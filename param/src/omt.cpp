// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/param/omt.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <numbers>
#include <numeric>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>

#include <Eigen/SparseCore>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "ballmap/param/ball_cell.h"
#include "incomplete_cholesky.h"
#include "power_diagram.h"

namespace ballmap {

namespace {

using Clock = std::chrono::steady_clock;
using Eigen::Vector3d;
using Eigen::VectorXd;
using SparseMatrix = Eigen::SparseMatrix<double>;

constexpr double kBallVolume = 4 * std::numbers::pi / 3;

// The smallest damped Newton step tried is 2^-kMaxExponent. Where a thin part of the solid is
// squeezed by the start, its image points are ~1e-5 apart with cells ~1e-13, and the first
// admissible steps can be ~2^-24; 2^-50 leaves room for that, and below it the step is at the
// rounding level of the heights.
constexpr int kMaxExponent = 50;

// A bound on the conjugate gradient steps of one Newton direction (incomplete-Cholesky preconditioned,
// they take tens to a few hundred); if it is reached, the direction is used as it is and the damped
// step decides.
constexpr int kMaxCgSteps = 5000;

// ω of the Newton systems' incomplete Cholesky preconditioner (see newton_direction).
constexpr double kRelaxation = 0.9;

// The direction to the sized targets (newton_targets) is taken with steps down to
// 2^-kSizedExponent: a smaller step along it gains too little; the plain Newton direction, whose
// smaller steps are what KMT's convergence rests on, takes over.
constexpr int kSizedExponent = 3;

// The first step tried is 2^kGrowth times the last accepted one (capped at 1).
constexpr int kGrowth = 2;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// The paper's cell W_u = {x : <x, p_u> + h_u >= <x, p_v> + h_v for all v} (eqs. 14-16) is the power
// cell of the weighted point (p_u, w_u), w_u = |p_u|² + 2 h_u, since the power distance is
// |x - p_u|² - w_u = |x|² - 2 (<x, p_u> + h_u), and |x|² is the same for every site.
VectorXd power_weights(const RowMatrixX3d& P, const VectorXd& h) { return P.rowwise().squaredNorm() + 2 * h; }

// Heights of the Voronoi diagram of the points t p_u: t <x, p_u> - t² |p_u|²/2 orders the sites as
// <x, p_u> - t |p_u|²/2 does (t > 0), so h_u = -t |p_u|²/2; t = 1 is Alg. 3's start.
VectorXd voronoi_heights(const RowMatrixX3d& P, double t) { return -t / 2 * P.rowwise().squaredNorm(); }

// The heights moved by a constant to sum zero (the cells do not change).
VectorXd centred(VectorXd h) {
  h.array() -= h.mean();
  return h;
}

void check_points(const RowMatrixX3d& P, const char* who) {
  if (P.rows() == 0) throw std::invalid_argument(std::string(who) + ": no points");
  for (int u = 0; u < P.rows(); ++u)
    if (!P.row(u).allFinite())
      throw std::invalid_argument(std::string(who) + ": point " + std::to_string(u) + " is not finite");
  const std::vector<std::pair<int, int>> same = coincident_points(P);
  if (!same.empty())
    throw std::invalid_argument(std::string(who) + ": points " + std::to_string(same[0].first) + " and " +
                                std::to_string(same[0].second) + " coincide");
}

void check_vector(const VectorXd& x, Eigen::Index n, const char* who, const char* what) {
  if (x.size() != n)
    throw std::invalid_argument(std::string(who) + ": " + what + " has " + std::to_string(x.size()) +
                                " entries for " + std::to_string(n) + " points");
  for (int u = 0; u < x.size(); ++u)
    if (!std::isfinite(x[u]))
      throw std::invalid_argument(std::string(who) + ": " + what + " " + std::to_string(u) + " is not finite");
}

void check_masses(const VectorXd& A, Eigen::Index n) {
  check_vector(A, n, "semi_discrete_omt", "mass");
  for (int u = 0; u < A.size(); ++u)
    if (!(A[u] > 0))
      throw std::invalid_argument("semi_discrete_omt: mass " + std::to_string(u) + " is not positive (" +
                                  std::to_string(A[u]) + ")");
}

// Runs f in an arena of `threads` threads (0: TBB's default arena).
template <class F>
auto in_arena(int threads, F&& f) {
  if (threads <= 0) return f();
  tbb::task_arena arena(threads);
  return arena.execute(std::forward<F>(f));
}

// The power diagram of one height vector, cut by the ball.
struct Diagram {
  VectorXd heights;
  std::vector<BallCell> cells;  // W_u(h) ∩ D³, one slot per site
  VectorXd volumes;             // w_u(h), eq. 17
  int empty = 0;
};

// What the evaluations share: the latest regular triangulation (the next one starts from it).
struct Work {
  detail::PowerDiagram power;
  int evaluations = 0, reused_triangulations = 0;
  double triangulation_seconds = 0, cells_seconds = 0, solve_seconds = 0;
};

// Site u's cell as the intersection of the half-spaces of its neighbours v:
// <x, p_u> + h_u >= <x, p_v> + h_v  <=>  <x, p_v - p_u> <= h_u - h_v. Hidden sites never get here.
void cell_halfspaces(const RowMatrixX3d& P, const VectorXd& h, const detail::PowerAdjacency& adjacency, int u,
                     std::vector<HalfSpace>& halfspaces) {
  halfspaces.clear();
  for (int k = adjacency.offset[u]; k < adjacency.offset[u + 1]; ++k) {
    const int v = adjacency.neighbours[k];
    halfspaces.push_back({(P.row(v) - P.row(u)).transpose(), h[u] - h[v], v});
  }
}

void make_empty(BallCell& cell) {
  cell.volume = 0;
  cell.centroid.setZero();
  cell.sphere_area = 0;
  cell.sphere_moment.setZero();
  cell.facets.clear();
}

// The diagram of heights h into d. Returns false as soon as some cell's volume is below `floor`
// (for a trial step: ε₀, which rejects it), leaving the remaining cells uncomputed; with floor > 0
// a hidden point (an empty cell) rejects the step before any cell is computed, as soon as the
// triangulation meets it. Every cell is computed into its own slot, so the result does not depend
// on the threads (nor does the verdict: whichever cell is found first, some cell is below the floor).
bool evaluate(const RowMatrixX3d& P, const VectorXd& h, double floor, Diagram& d, Work& work) {
  ++work.evaluations;
  const Clock::time_point start = Clock::now();
  d.heights = h;
  const bool complete = work.power.compute(P, power_weights(P, h), floor > 0);
  const Clock::time_point triangulated = Clock::now();
  work.triangulation_seconds += std::chrono::duration<double>(triangulated - start).count();
  if (!complete) return false;
  work.reused_triangulations += work.power.reused();
  const detail::PowerAdjacency& adjacency = work.power.adjacency();

  const int n = static_cast<int>(P.rows());
  d.cells.resize(n);
  tbb::enumerable_thread_specific<std::vector<HalfSpace>> scratch;
  std::atomic<bool> below_floor = false;
  tbb::parallel_for(tbb::blocked_range<int>(0, n, 32), [&](const tbb::blocked_range<int>& range) {
    std::vector<HalfSpace>& halfspaces = scratch.local();
    for (int u = range.begin(); u != range.end() && !below_floor.load(std::memory_order_relaxed); ++u) {
      if (adjacency.hidden[u]) {
        make_empty(d.cells[u]);
        continue;
      }
      cell_halfspaces(P, h, adjacency, u, halfspaces);
      ball_cell(halfspaces, d.cells[u]);
      if (floor > 0 && d.cells[u].volume < floor) below_floor = true;
    }
  });
  work.cells_seconds += seconds_since(triangulated);
  if (below_floor) return false;
  d.volumes.resize(n);
  d.empty = 0;
  for (int u = 0; u < n; ++u) {
    d.volumes[u] = d.cells[u].volume;
    d.empty += d.volumes[u] <= 0;
  }
  return true;
}

// The gradient w - A of eq. 26 measured relative to the masses: max_u |w_u - A_u| / A_u (what the
// damping and the stopping test watch) and its RMS over cells. Sequential sums: deterministic.
struct Residual {
  double max_rel = 0, rms_rel = 0;
};

Residual residual(const VectorXd& w, const VectorXd& A) {
  Residual r;
  double rel2 = 0;
  for (int u = 0; u < w.size(); ++u) {
    const double rel = std::abs(w[u] - A[u]) / A[u];
    rel2 += rel * rel;
    r.max_rel = std::max(r.max_rel, rel);
  }
  r.rms_rel = std::sqrt(rel2 / static_cast<double>(w.size()));
  return r;
}

// The Hessian of eq. 27, lower triangle: -k_uv off the diagonal, Σ_v k_uv on it, with
// k_uv = area(W_u ∩ W_v ∩ D³) / |p_u - p_v|. Each facet is seen from both of its cells; taking the
// mean of the two areas keeps the matrix symmetric and its rows summing to zero also where the two
// computations differ by rounding. The triplets are summed in a fixed order.
SparseMatrix hessian(const RowMatrixX3d& P, const std::vector<BallCell>& cells) {
  const int n = static_cast<int>(P.rows());
  std::vector<Eigen::Triplet<double>> entries;
  std::size_t facets = 0;
  for (const BallCell& cell : cells) facets += cell.facets.size();
  entries.reserve(facets + n);
  VectorXd diagonal = VectorXd::Zero(n);
  for (int u = 0; u < n; ++u)
    for (const BallCellFacet& f : cells[u].facets) {
      const int v = f.id;
      const double k = f.area / (P.row(u) - P.row(v)).norm() / 2;
      entries.emplace_back(std::max(u, v), std::min(u, v), -k);
      diagonal[u] += k;
      diagonal[v] += k;
    }
  for (int u = 0; u < n; ++u) entries.emplace_back(u, u, diagonal[u]);
  SparseMatrix H(n, n);
  H.setFromTriplets(entries.begin(), entries.end());
  return H;
}

// The first vertex of every connected piece of the graph of H's off-diagonal entries (one piece
// when every cell is non-empty, as the cells then tile the connected ball).
std::vector<int> piece_roots(const SparseMatrix& lower) {
  const int n = static_cast<int>(lower.rows());
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int u) {
    while (parent[u] != u) u = parent[u] = parent[parent[u]];
    return u;
  };
  for (int j = 0; j < n; ++j)
    for (SparseMatrix::InnerIterator it(lower, j); it; ++it)
      if (it.row() != j && it.value() != 0) {
        const int a = find(static_cast<int>(it.row())), b = find(j);
        parent[std::max(a, b)] = std::min(a, b);
      }
  std::vector<int> roots;
  for (int u = 0; u < n; ++u)
    if (find(u) == u) roots.push_back(u);
  return roots;
}

// Fixes the gauge. Adding a constant to all heights changes no cell, and H is a graph Laplacian,
// singular with the constants (on each connected piece) as its kernel. Adding the rank-one term
// H_rr e_r e_rᵀ at one vertex r of every piece (1 where H_rr = 0: an isolated empty cell) makes it
// positive definite without touching its sparsity; as the gradient sums to zero over a piece of
// non-empty cells (they tile the ball), this is the same as solving with δh_r = 0 there.
// Returns the roots.
std::vector<int> fix_gauge(SparseMatrix& lower) {
  std::vector<int> roots = piece_roots(lower);
  for (int r : roots) {
    double& d = lower.coeffRef(r, r);
    d = d > 0 ? 2 * d : 1;
  }
  return roots;
}

// The relative residual max_u |b - H δh|_u / A_u of the Newton system, from the residual
// `gauged` = b - H' δh of the gauge-fixed H' (fix_gauge), which differs from it at the root r by
// H_rr δh_r. With one piece (every cell non-empty, as in every Newton iteration) the entries of
// b - H δh sum to zero (b's do, and H's columns), so its root entry is minus the sum of the others;
// for several pieces, `gauged` is taken as it is.
double relative_residual(const VectorXd& gauged, const VectorXd& inverse_mass, const std::vector<int>& roots) {
  const double others = gauged.cwiseProduct(inverse_mass).cwiseAbs().maxCoeff();
  if (roots.size() != 1) return others;
  const int r = roots[0];
  return std::max(others, std::abs(gauged.sum() - gauged[r]) * inverse_mass[r]);
}

// The volumes T the Newton step aims at. A cell that must grow by a large factor A/w is where the
// linear model of the volumes fails: its faces must move out by about r((A/w)^(1/3) - 1) (r its
// size), while the model, whose slope is the cell's area ~3w/r, moves them by r(A/w - 1)/3, far
// past its neighbours, which it hides. So a growing cell u (w_u < A_u) whose relative error is at
// most half the largest aims at C_u = w_u (3 (A_u/w_u)^(1/3) - 2) <= A_u, the target of Newton's
// method on its size w_u^(1/3); the other cells aim at λ A_u, with λ making ΣT = ΣA (w - T must
// sum to zero, as H's columns do). λ - 1 is held to a quarter of the largest relative error, and
// to 1, by moving the C_u towards A_u: then, in the linear model, every cell's relative error
// falls by the factor (1 - 3τ/4) at least (the damping test asks (1 - τ/2)), and no cell is sent
// to more than twice its mass (where growing cells hold most of the mass, the plain targets are
// all but kept). As C - A = O((A - w)²/A), so is T - A near the solution, and the convergence
// stays quadratic.
VectorXd newton_targets(const VectorXd& w, const VectorXd& A, double max_rel_error) {
  const int n = static_cast<int>(A.size());
  VectorXd C = A;
  std::vector<char> growing(n, 0);  // aims at C_u
  double deficit = 0, rest = 0;
  for (int u = 0; u < n; ++u)
    if (w[u] < A[u] && A[u] - w[u] <= max_rel_error / 2 * A[u]) {
      growing[u] = 1;
      C[u] = w[u] * (3 * std::cbrt(A[u] / w[u]) - 2);
      deficit += A[u] - C[u];
    } else {
      rest += A[u];
    }
  if (!(deficit > 0) || !(rest > 0)) return A;
  const double allowed = std::min(deficit, std::min(4.0, max_rel_error) / 4 * rest);
  const double beta = 1 - allowed / deficit, lambda = 1 + allowed / rest;
  VectorXd T(n);
  for (int u = 0; u < n; ++u) T[u] = growing[u] ? C[u] + beta * (A[u] - C[u]) : lambda * A[u];
  return T;
}

// The Newton system of one iterate: H (eq. 27) with its gauge fixed, and its preconditioner.
struct NewtonSystem {
  SparseMatrix H;
  std::vector<int> roots;
  detail::IncompleteCholesky preconditioner;

  NewtonSystem(const RowMatrixX3d& P, const Diagram& d)
      : H(hessian(P, d.cells)), roots(fix_gauge(H)), preconditioner(H, kRelaxation) {}
};

// The Newton direction δh with H δh = w - T (Alg. 3's w - A; with sized_targets, T from
// newton_targets), by conjugate gradients preconditioned with a relaxed modified incomplete
// Cholesky factorization: for these 3-D graph Laplacians it is several times faster than a
// complete sparse Cholesky factorization (whose factor fills in heavily). The sites' own order (a
// mesh's, with its locality) beats AMD here. ω = 1 (row sums kept) breaks down on these nearly
// singular Laplacians; kRelaxation < 1 keeps most of its gain over IC(0).
// The solve is inexact, and measured as the Newton iteration measures its residual, relative to
// the masses: it stops when max_u |(H δh - (w - T))_u| / A_u <= η · max_rel_error with
// η = 10⁻² min(1, max_rel_error); η proportional to the residual keeps Newton's convergence
// quadratic (Dembo–Eisenstat–Steihaug 1982). A Euclidean stopping test would be ruled by the big
// cells and leave the direction wrong by orders of magnitude on cells 10⁵ times smaller.
VectorXd newton_direction(const NewtonSystem& system, const Diagram& d, const VectorXd& A, double max_rel_error,
                          bool sized_targets, Work& work) {
  const Clock::time_point start = Clock::now();
  const auto Hfull = system.H.selfadjointView<Eigen::Lower>();
  const VectorXd inverse_mass = A.cwiseInverse();
  const double target = 1e-2 * std::min(1.0, max_rel_error) * max_rel_error;
  VectorXd delta = VectorXd::Zero(A.size());
  VectorXd residual = d.volumes - (sized_targets ? newton_targets(d.volumes, A, max_rel_error) : A);
  VectorXd z(A.size());
  system.preconditioner.solve(residual, z);
  VectorXd p = z, Hp(A.size());
  double rz = residual.dot(z);
  for (int k = 0; k < kMaxCgSteps && relative_residual(residual, inverse_mass, system.roots) > target; ++k) {
    Hp.noalias() = Hfull * p;
    const double alpha = rz / p.dot(Hp);
    delta += alpha * p;
    residual -= alpha * Hp;
    system.preconditioner.solve(residual, z);
    const double rz_next = residual.dot(z);
    p = z + (rz_next / rz) * p;
    rz = rz_next;
  }
  work.solve_seconds += seconds_since(start);
  return delta;
}

// The start h⁰ (see semi_discrete_omt): the given heights or Alg. 3's, and if a cell of those is
// empty, the Voronoi diagram of the points pulled into the ball. False if that one still has
// empty cells (points closer than rounding), from which the damped Newton cannot start.
bool start(const RowMatrixX3d& P, const OmtOptions& options, Diagram& d, Work& work) {
  evaluate(P, centred(options.initial_heights.size() ? options.initial_heights : voronoi_heights(P, 1)), 0, d, work);
  if (d.empty == 0) return true;
  const double t = 1 / std::max(1.0, P.rowwise().norm().maxCoeff());
  evaluate(P, centred(voronoi_heights(P, t)), 0, d, work);
  return d.empty == 0;
}

void copy_cells(const Diagram& d, VectorXd& volumes, RowMatrixX3d& centroids, RowMatrixX3d& sphere_centroids,
                VectorXd& sphere_areas) {
  const int n = static_cast<int>(d.cells.size());
  volumes = d.volumes;
  centroids.resize(n, 3);
  sphere_centroids.setZero(n, 3);
  sphere_areas.resize(n);
  for (int u = 0; u < n; ++u) {
    const BallCell& c = d.cells[u];
    centroids.row(u) = c.centroid.transpose();
    sphere_areas[u] = c.sphere_area;
    if (c.sphere_area > 0) sphere_centroids.row(u) = c.sphere_moment.normalized().transpose();
  }
}

OmtIteration record(int iteration, double step, const Diagram& d, const Residual& r, Clock::time_point start) {
  OmtIteration it;
  it.iteration = iteration;
  it.max_rel_error = r.max_rel;
  it.rms_rel_error = r.rms_rel;
  it.step = step;
  it.empty_cells = d.empty;
  for (int u = 0; u < d.volumes.size(); ++u) it.total_volume += d.volumes[u];
  it.seconds = seconds_since(start);
  return it;
}

// The trial iterate h - step·δh (centred), into `trial`: accepted if every mass stays >= ε₀ and the
// relative residual drops to (1 - step/2)·max_u |w_u - A_u| / A_u or below; `rt` is then its residual.
bool damped_step_accepted(const RowMatrixX3d& P, const VectorXd& A, const Diagram& current, const VectorXd& delta,
                          double step, double eps0, const Residual& r, Diagram& trial, Residual& rt, Work& work) {
  if (!evaluate(P, centred(current.heights - step * delta), eps0, trial, work)) return false;
  rt = residual(trial.volumes, A);
  return rt.max_rel <= (1 - step / 2) * r.max_rel;
}

OmtResult solve(const RowMatrixX3d& P, const VectorXd& A, const OmtOptions& options,
                const std::function<void(const OmtIteration&)>& progress) {
  const Clock::time_point clock = Clock::now();
  OmtResult result;
  Work work;
  Diagram current, trial;
  const bool startable = start(P, options, current, work);

  // Kitagawa–Mérigot–Thibert's damped Newton: every accepted iterate keeps all masses >= ε₀ and
  // shrinks the residual by the factor (1 - step/2) at least. KMT state it for the Euclidean norm of
  // w - A; their argument (w(h - τδ) - A = (1 - τ)(w - A) + O(τ²) along the Newton direction) holds
  // in any norm, and we take the relative one that the stopping test uses. The Euclidean norm is
  // ruled by the large cells and reaches their rounding level (~1e-13 for 10⁵ cells) while cells
  // 10⁵ times smaller are still far from their tolerance; then no step passes it.
  // KMT take the largest acceptable step
  // 2^-k, trying k = 0, 1, 2, ...; we search for it from k_g = the last accepted exponent - kGrowth
  // (0 at first): k_g itself, then k_g + 1, + 2, + 4, ... until a step is accepted, then by
  // bisection between that one and the last rejected. Where the acceptable steps are an interval
  // [0, 2^-k*] (the usual case) this finds 2^-k* itself when k* >= k_g, in about 2 log2(k* - k_g)
  // diagrams rather than k* - k_g; full steps return within a few iterations (the quadratic end).
  const double eps0 = std::min(current.volumes.minCoeff(), A.minCoeff()) / 2;
  Residual r = residual(current.volumes, A);
  auto report = [&](double step) {
    result.history.push_back(record(result.iterations, step, current, r, clock));
    if (progress) progress(result.history.back());
  };
  report(0);
  int last_exponent = 0;
  Diagram best;
  Residual rbest;
  // The largest acceptable step 2^-k along delta, k <= cap, searched as above into best/rbest;
  // -1 if none is found.
  auto search = [&](const VectorXd& delta, int cap) {
    Residual rt;
    int rejected = std::max(0, last_exponent - kGrowth) - 1;  // the largest exponent rejected so far
    int exponent = -1;                                         // the smallest accepted
    auto probe = [&](int k) {
      if (damped_step_accepted(P, A, current, delta, std::ldexp(1.0, -k), eps0, r, trial, rt, work)) {
        exponent = k;
        std::swap(best, trial);
        rbest = rt;
      } else {
        rejected = k;
      }
    };
    int below_cap = rejected;  // the last exponent rejected before the cap was tried
    for (int k = rejected + 1, increment = 1; exponent < 0 && rejected < cap; k = rejected + increment, increment *= 2) {
      if (k >= cap) below_cap = rejected;
      probe(std::min(k, cap));
    }
    // In exact arithmetic every step below some τ* > 0 passes (KMT); in doubles the smallest steps'
    // decrease is lost in rounding. If the doubling jumped over the acceptable steps to the cap, the
    // largest of them lies between the last exponent rejected before the cap and the cap.
    if (cap == kMaxExponent)
      for (int k = below_cap + 1; exponent < 0 && k < cap; ++k) probe(k);
    if (exponent >= 0)
      while (exponent - rejected > 1) probe((rejected + exponent) / 2);
    return exponent;
  };
  while (startable && r.max_rel > options.tolerance && result.iterations < options.max_iterations) {
    // The direction to the sized targets first (newton_targets), for steps down to
    // 2^-kSizedExponent; where they do not reach that far (a start that squeezes cells by orders
    // of magnitude), the plain Newton direction with the whole search.
    const Clock::time_point assembly = Clock::now();
    const NewtonSystem system(P, current);
    work.solve_seconds += seconds_since(assembly);
    int exponent = -1;
    if (last_exponent - kGrowth < kSizedExponent)
      exponent = search(newton_direction(system, current, A, r.max_rel, true, work), kSizedExponent);
    if (exponent < 0) exponent = search(newton_direction(system, current, A, r.max_rel, false, work), kMaxExponent);
    if (exponent < 0) break;
    last_exponent = exponent;
    std::swap(current, best);
    r = rbest;
    ++result.iterations;
    report(std::ldexp(1.0, -exponent));
  }

  result.heights = current.heights;
  copy_cells(current, result.volumes, result.centroids, result.sphere_centroids, result.sphere_areas);
  result.converged = r.max_rel <= options.tolerance;
  result.max_rel_error = r.max_rel;
  result.rms_rel_error = r.rms_rel;
  result.empty_cells = current.empty;
  result.evaluations = work.evaluations;
  result.reused_triangulations = work.reused_triangulations;
  result.triangulation_seconds = work.triangulation_seconds;
  result.cells_seconds = work.cells_seconds;
  result.solve_seconds = work.solve_seconds;
  result.seconds = seconds_since(clock);
  return result;
}

}  // namespace

std::vector<std::pair<int, int>> coincident_points(const RowMatrixX3d& P) {
  std::vector<int> order(P.rows());
  std::iota(order.begin(), order.end(), 0);
  auto less = [&](int a, int b) {
    return std::tuple(P(a, 0), P(a, 1), P(a, 2), a) < std::tuple(P(b, 0), P(b, 1), P(b, 2), b);
  };
  std::sort(order.begin(), order.end(), less);
  std::vector<std::pair<int, int>> pairs;
  for (std::size_t k = 1, first = 0; k < order.size(); ++k) {
    if (P.row(order[k]) != P.row(order[first])) first = k;
    else pairs.emplace_back(order[first], order[k]);
  }
  std::sort(pairs.begin(), pairs.end(), [](const auto& x, const auto& y) { return x.second < y.second; });
  return pairs;
}

OmtResult semi_discrete_omt(const RowMatrixX3d& P, const VectorXd& A, const OmtOptions& options,
                            const std::function<void(const OmtIteration&)>& progress) {
  check_points(P, "semi_discrete_omt");
  check_masses(A, P.rows());
  if (options.initial_heights.size()) check_vector(options.initial_heights, P.rows(), "semi_discrete_omt", "initial height");
  const VectorXd masses = A * (kBallVolume / A.sum());
  return in_arena(options.threads, [&] { return solve(P, masses, options, progress); });
}

BallPowerCells ball_power_cells(const RowMatrixX3d& P, const VectorXd& heights, int threads) {
  check_points(P, "ball_power_cells");
  check_vector(heights, P.rows(), "ball_power_cells", "height");
  return in_arena(threads, [&] {
    Diagram d;
    Work work;
    evaluate(P, heights, 0, d, work);
    BallPowerCells cells;
    copy_cells(d, cells.volumes, cells.centroids, cells.sphere_centroids, cells.sphere_areas);
    cells.empty_cells = d.empty;
    cells.hidden_points = work.power.adjacency().hidden_count;
    return cells;
  });
}

}  // namespace ballmap
