// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/fit/iga_poisson.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>

#include <Eigen/CholmodSupport>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SparseCore>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "ballmap/fit/element_quadrature.h"
#include "ballmap/fit/gauss_legendre.h"
#include "ballmap/fit/iga_basis.h"
#include "ballmap/fit/refinement_operator.h"

namespace ballmap {

namespace {

// The Gauss rule with p_d+1 points on every element of every direction of V.
struct ElementRules {
  std::array<std::vector<Eigen::VectorXd>, 3> nodes, weights;  // [direction][element]: p_d+1 each
  explicit ElementRules(const TensorVolume& V) {
    for (int d = 0; d < 3; ++d) {
      const auto b = V.bases[d].breakpoints();
      for (size_t e = 0; e + 1 < b.size(); ++e) {
        Eigen::VectorXd x, w;
        gauss_legendre(V.bases[d].degree() + 1, b[e], b[e + 1], x, w);
        nodes[d].push_back(x);
        weights[d].push_back(w);
      }
    }
  }
  int elements(int d) const { return static_cast<int>(nodes[d].size()); }
};

// For every global function: its index among the free (interior) or among the boundary functions.
struct DofSlots {
  std::vector<int> slot;
  int free = 0, boundary = 0;
  explicit DofSlots(const MultipatchDofs& dofs) : slot(dofs.count) {
    for (int g = 0; g < dofs.count; ++g) slot[g] = dofs.on_boundary[g] ? boundary++ : free++;
  }
};

// The boundary coefficients (slots.boundary): L2 projection of g onto the trace of the space.
Eigen::VectorXd boundary_projection(const Multipatch& mp, const MultipatchDofs& dofs, const DofSlots& slots, const ScalarField& g) {
  std::vector<Eigen::Triplet<double>> mass;
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(slots.boundary);
  for (const PatchSide& s : mp.boundary) {
    const TensorVolume& V = mp.patches[s.patch];
    const ElementRules R(V);
    const int d = side_direction(s.side), t0 = d == 0 ? 1 : 0, t1 = d == 2 ? 1 : 2;
    const std::array<int, 3> p{V.bases[0].degree(), V.bases[1].degree(), V.bases[2].degree()};
    const int normal_local = side_at_end(s.side) ? p[d] : 0;  // of the side's functions, in the element
    Eigen::Vector3d uvw;
    uvw(d) = side_at_end(s.side) ? V.bases[d].hi() : V.bases[d].lo();
    std::vector<int> on_side;  // element-local indices of the side's functions
    for (int a = 0; a < (p[0] + 1) * (p[1] + 1) * (p[2] + 1); ++a) {
      const std::array<int, 3> ijk{a % (p[0] + 1), a / (p[0] + 1) % (p[1] + 1), a / ((p[0] + 1) * (p[1] + 1))};
      if (ijk[d] == normal_local) on_side.push_back(a);
    }
    const int ns = static_cast<int>(on_side.size());
    for (int e1 = 0; e1 < R.elements(t1); ++e1)
      for (int e0 = 0; e0 < R.elements(t0); ++e0) {
        Eigen::MatrixXd Me = Eigen::MatrixXd::Zero(ns, ns);  // the face element's mass matrix
        std::vector<int> rows;                                // its functions' boundary slots
        for (int q1 = 0; q1 <= p[t1]; ++q1)
          for (int q0 = 0; q0 <= p[t0]; ++q0) {
            uvw(t0) = R.nodes[t0][e0](q0);
            uvw(t1) = R.nodes[t1][e1](q1);
            const VolumeBasisAt B = volume_basis_at(V, uvw);
            if (rows.empty())
              for (int a : on_side) rows.push_back(slots.slot[dofs.global[s.patch][B.local[a]]]);
            const double dS =
                R.weights[t0][e0](q0) * R.weights[t1][e1](q1) * B.jacobian.col(t0).cross(B.jacobian.col(t1)).norm();
            Eigen::VectorXd N(ns);
            for (int a = 0; a < ns; ++a) N(a) = B.values(on_side[a]);
            Me.noalias() += dS * N * N.transpose();
            const double gx = g(B.point);
            for (int a = 0; a < ns; ++a) rhs(rows[a]) += dS * gx * N(a);
          }
        for (int b = 0; b < ns; ++b)
          for (int a = 0; a < ns; ++a) mass.emplace_back(rows[a], rows[b], Me(a, b));
      }
  }
  Eigen::SparseMatrix<double> M(slots.boundary, slots.boundary);
  M.setFromTriplets(mass.begin(), mass.end());
  Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>> cholesky(M);
  if (cholesky.info() != Eigen::Success) throw std::runtime_error("Poisson: the boundary mass matrix is singular");
  return cholesky.solve(rhs);
}

using RowMatrix = Eigen::SparseMatrix<double, Eigen::RowMajor, int>;

// K := the free-free stiffness pattern, all zeros, both triangles (row r holds its columns in
// increasing order): functions of a patch whose indices differ by at most p_d in every direction
// (a superset of those sharing an element). Filled in place: Eigen 3.4's SparseMatrix has no
// move constructor, and a copy of the finest matrix would double the peak memory.
void free_pattern(const Multipatch& mp, const MultipatchDofs& dofs, const DofSlots& slots, RowMatrix& K) {
  std::vector<std::vector<int>> columns(slots.free);  // by row
  for (size_t pi = 0; pi < mp.patches.size(); ++pi) {
    const TensorVolume& V = mp.patches[pi];
    const std::array<int, 3> n{V.count(0), V.count(1), V.count(2)};
    const std::array<int, 3> p{V.bases[0].degree(), V.bases[1].degree(), V.bases[2].degree()};
    for (int k = 0; k < n[2]; ++k)
      for (int j = 0; j < n[1]; ++j)
        for (int i = 0; i < n[0]; ++i) {
          const int gr = dofs.global[pi][V.index(i, j, k)];
          if (dofs.on_boundary[gr]) continue;
          std::vector<int>& row = columns[slots.slot[gr]];
          if (row.empty()) row.reserve((2 * p[0] + 1) * (2 * p[1] + 1) * (2 * p[2] + 1));  // an interior row's neighbours
          for (int kk = std::max(0, k - p[2]); kk <= std::min(n[2] - 1, k + p[2]); ++kk)
            for (int jj = std::max(0, j - p[1]); jj <= std::min(n[1] - 1, j + p[1]); ++jj)
              for (int ii = std::max(0, i - p[0]); ii <= std::min(n[0] - 1, i + p[0]); ++ii) {
                const int gc = dofs.global[pi][V.index(ii, jj, kk)];
                if (!dofs.on_boundary[gc]) row.push_back(slots.slot[gc]);
              }
        }
  }
  std::vector<long> start(slots.free + 1, 0);
  for (int r = 0; r < slots.free; ++r) {
    std::sort(columns[r].begin(), columns[r].end());
    columns[r].erase(std::unique(columns[r].begin(), columns[r].end()), columns[r].end());
    start[r + 1] = start[r] + static_cast<long>(columns[r].size());
  }
  if (start[slots.free] > std::numeric_limits<int>::max())
    throw std::runtime_error("Poisson: " + std::to_string(start[slots.free]) + " stiffness entries exceed the index type");
  K.resize(slots.free, slots.free);
  K.resizeNonZeros(static_cast<Eigen::Index>(start[slots.free]));
  for (int r = 0; r <= slots.free; ++r) K.outerIndexPtr()[r] = static_cast<int>(start[r]);
  for (int r = 0; r < slots.free; ++r) {
    std::copy(columns[r].begin(), columns[r].end(), K.innerIndexPtr() + start[r]);
    std::vector<int>().swap(columns[r]);
  }
  std::fill(K.valuePtr(), K.valuePtr() + K.nonZeros(), 0.0);
}

// The free-free stiffness K (full rows) and the load F = ∫f φ_i − K_iB u_B of the free functions.
// Per patch, elements are visited colour by colour (e_d mod p_d+1 in every direction): two
// elements of one colour share no function, so a colour's elements are computed and added in
// parallel, every entry receiving at most one term per colour in colour order (deterministic).
void assemble(const Multipatch& mp, const MultipatchDofs& dofs, const DofSlots& slots, const Eigen::VectorXd& uB,
              const ScalarField& f, RowMatrix& K, Eigen::VectorXd& F) {
  free_pattern(mp, dofs, slots, K);
  F = Eigen::VectorXd::Zero(slots.free);
  const int* outer = K.outerIndexPtr();
  const int* inner = K.innerIndexPtr();
  double* values = K.valuePtr();
  for (size_t pi = 0; pi < mp.patches.size(); ++pi) {
    const TensorVolume& V = mp.patches[pi];
    const std::array<int, 3> p{V.bases[0].degree(), V.bases[1].degree(), V.bases[2].degree()};
    const VolumeQuadrature Q(V, {p[0] + 1, p[1] + 1, p[2] + 1});
    // Per control index: the free slot (>= 0) or −1 − the boundary slot.
    std::vector<int> code(V.control.rows());
    for (size_t c = 0; c < code.size(); ++c) {
      const int g = dofs.global[pi][c];
      code[c] = dofs.on_boundary[g] ? -1 - slots.slot[g] : slots.slot[g];
    }
    for (int c2 = 0; c2 <= p[2]; ++c2)
      for (int c1 = 0; c1 <= p[1]; ++c1)
        for (int c0 = 0; c0 <= p[0]; ++c0) {
          std::vector<std::array<int, 3>> colour;
          for (int e2 = c2; e2 < Q.elements(2); e2 += p[2] + 1)
            for (int e1 = c1; e1 < Q.elements(1); e1 += p[1] + 1)
              for (int e0 = c0; e0 < Q.elements(0); e0 += p[0] + 1) colour.push_back({e0, e1, e2});
          tbb::parallel_for(tbb::blocked_range<size_t>(0, colour.size()), [&](const tbb::blocked_range<size_t>& range) {
            ElementPoints ep;
            Eigen::MatrixXd Ke;                    // the lower triangle of ∫∇N_a·∇N_b
            Eigen::VectorXd fq;                    // dx·f at the nodes
            std::vector<std::pair<int, int>> free;  // (free slot, local index), by slot
            for (size_t ci = range.begin(); ci < range.end(); ++ci) {
              element_points(V, Q, colour[ci], ep);
              const int nl = static_cast<int>(ep.local.size()), nq = static_cast<int>(ep.dx.size());
              fq.resize(nq);
              for (int q = 0; q < nq; ++q) {
                ep.gradients.middleRows<3>(3 * q) *= std::sqrt(ep.dx(q));  // now √dx ∇N_a
                fq(q) = ep.dx(q) * f(ep.points.col(q));
              }
              Ke.setZero(nl, nl);
              Ke.selfadjointView<Eigen::Lower>().rankUpdate(ep.gradients.transpose());
              const Eigen::VectorXd Fe = ep.values * fq;
              free.clear();
              for (int a = 0; a < nl; ++a)
                if (code[ep.local[a]] >= 0) free.emplace_back(code[ep.local[a]], a);
              std::sort(free.begin(), free.end());
              for (const auto& [ra, a] : free) {
                double Fa = Fe(a);
                // Merge the row's columns with the element's free slots (both increasing), from the first.
                long k = std::lower_bound(inner + outer[ra], inner + outer[ra + 1], free.front().first) - inner;
                for (const auto& [rb, b] : free) {
                  while (inner[k] < rb) ++k;  // the pattern holds rb
                  values[k] += a >= b ? Ke(a, b) : Ke(b, a);
                }
                for (int b = 0; b < nl; ++b)
                  if (const int cb = code[ep.local[b]]; cb < 0) Fa -= (a >= b ? Ke(a, b) : Ke(b, a)) * uB(-1 - cb);
                F(ra) += Fa;
              }
            }
          });
        }
  }
}

// y = K x, rows in parallel (each row summed in storage order: deterministic).
void multiply(const RowMatrix& K, const Eigen::VectorXd& x, Eigen::VectorXd& y) {
  y.resize(K.rows());
  const int* outer = K.outerIndexPtr();
  const int* inner = K.innerIndexPtr();
  const double* values = K.valuePtr();
  tbb::parallel_for(tbb::blocked_range<int>(0, static_cast<int>(K.rows()), 2048), [&](const tbb::blocked_range<int>& range) {
    for (int r = range.begin(); r < range.end(); ++r) {
      double s = 0;
      for (int k = outer[r]; k < outer[r + 1]; ++k) s += values[k] * x(inner[k]);
      y(r) = s;
    }
  });
}

// One Gauss–Seidel sweep on K x = b, rows in increasing (forward) or decreasing order.
void gauss_seidel(const RowMatrix& K, const Eigen::VectorXd& inverse_diagonal, const Eigen::VectorXd& b, Eigen::VectorXd& x,
                  bool forward) {
  const int n = static_cast<int>(K.rows());
  const int* outer = K.outerIndexPtr();
  const int* inner = K.innerIndexPtr();
  const double* values = K.valuePtr();
  for (int i = 0; i < n; ++i) {
    const int r = forward ? i : n - 1 - i;
    double s = b(r);
    for (int k = outer[r]; k < outer[r + 1]; ++k) s -= values[k] * x(inner[k]);
    x(r) += s * inverse_diagonal(r);
  }
}

using Cholesky = Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>, Eigen::Lower>;

}  // namespace

struct PoissonHierarchy::Impl {
  // A level of the multigrid hierarchy: a CHOLMOD level (the coarsest kept) or a PCG level.
  struct Level {
    std::unique_ptr<Cholesky> factor;  // CHOLMOD level
    RowMatrix K;                       // PCG level: free-free stiffness, full rows
    Eigen::VectorXd inverse_diagonal;  // PCG level: 1 / K_ii
    RowMatrix P;                       // PCG level: previous level's free functions -> this level's
  };
  ScalarField f, g;
  PoissonSolverOptions options;
  std::vector<std::unique_ptr<Level>> levels;  // coarse to fine: levels[0] CHOLMOD, the others PCG
  // The previous solve: its geometry, numbering and coefficients (for the next prolongation).
  Multipatch last_mp;
  MultipatchDofs last_dofs;
  Eigen::VectorXd last_coefficients;

  // x = B_l b: the V-cycle of level l (the factorization's solve on the CHOLMOD level).
  void precondition(size_t l, const Eigen::VectorXd& b, Eigen::VectorXd& x) const {
    const Level& L = *levels[l];
    if (L.factor) {
      x = L.factor->solve(b);
      return;
    }
    x = Eigen::VectorXd::Zero(b.size());
    for (int s = 0; s < options.smoothing_steps; ++s) gauss_seidel(L.K, L.inverse_diagonal, b, x, true);
    Eigen::VectorXd r;
    multiply(L.K, x, r);
    r = b - r;
    const Eigen::VectorXd rc = L.P.transpose() * r;
    Eigen::VectorXd ec;
    precondition(l - 1, rc, ec);
    x += L.P * ec;
    for (int s = 0; s < options.smoothing_steps; ++s) gauss_seidel(L.K, L.inverse_diagonal, b, x, false);
  }

  // Preconditioned CG on the finest level from x; returns the iterations, sets the relative residual.
  int conjugate_gradients(const Eigen::VectorXd& b, Eigen::VectorXd& x, double& relative_residual) const {
    const RowMatrix& K = levels.back()->K;
    const double bnorm = b.norm();
    if (bnorm == 0) {
      x.setZero();
      relative_residual = 0;
      return 0;
    }
    Eigen::VectorXd r, z, q;
    multiply(K, x, r);
    r = b - r;
    precondition(levels.size() - 1, r, z);
    Eigen::VectorXd d = z;
    double rz = r.dot(z);
    for (int it = 0; it < options.cg_max_iterations; ++it) {
      relative_residual = r.norm() / bnorm;
      if (relative_residual <= options.cg_tolerance) return it;
      multiply(K, d, q);
      const double alpha = rz / d.dot(q);
      x += alpha * d;
      r -= alpha * q;
      precondition(levels.size() - 1, r, z);
      const double rz_next = r.dot(z);
      d = z + (rz_next / rz) * d;
      rz = rz_next;
    }
    relative_residual = r.norm() / bnorm;
    if (relative_residual <= options.cg_tolerance) return options.cg_max_iterations;
    throw std::runtime_error("Poisson: PCG reached relative residual " + std::to_string(relative_residual) + " after " +
                             std::to_string(options.cg_max_iterations) + " iterations (tolerance " +
                             std::to_string(options.cg_tolerance) + ")");
  }
};

PoissonHierarchy::PoissonHierarchy(ScalarField f, ScalarField g, PoissonSolverOptions options)
    : impl_(std::make_unique<Impl>()) {
  impl_->f = std::move(f);
  impl_->g = std::move(g);
  impl_->options = options;
}

PoissonHierarchy::~PoissonHierarchy() = default;

PoissonSolution PoissonHierarchy::solve(const Multipatch& mp) {
  if (mp.patches.empty()) throw std::invalid_argument("Poisson: no patch");
  if (mp.boundary.empty()) throw std::invalid_argument("Poisson: no boundary side for the Dirichlet data");
  Impl& h = *impl_;
  PoissonSolution s;
  s.dofs = number_dofs(mp);
  const DofSlots slots(s.dofs);
  s.boundary_dofs = slots.boundary;
  const Eigen::VectorXd uB = boundary_projection(mp, s.dofs, slots, h.g);
  auto level = std::make_unique<Impl::Level>();
  Eigen::VectorXd F;
  assemble(mp, s.dofs, slots, uB, h.f, level->K, F);
  Eigen::VectorXd uI = Eigen::VectorXd::Zero(slots.free);
  if (h.levels.empty() || slots.free <= h.options.direct_max_free) {
    s.solver = "cholmod";
    if (slots.free > 0) {
      level->factor = std::make_unique<Cholesky>(Eigen::SparseMatrix<double>(level->K));
      if (level->factor->info() != Eigen::Success)
        throw std::runtime_error("Poisson: the stiffness matrix is not positive definite");
      uI = level->factor->solve(F);
      Eigen::VectorXd r;
      multiply(level->K, uI, r);
      s.residual = F.norm() > 0 ? (F - r).norm() / F.norm() : 0;
    }
    level->K = RowMatrix();  // the factorization replaces it
    h.levels.clear();         // and the coarser levels: the V-cycles stop here
    h.levels.push_back(std::move(level));
  } else {
    s.solver = "pcg";
    const RowMatrix P = multipatch_prolongation(h.last_mp, h.last_dofs, mp, s.dofs);
    const DofSlots coarse(h.last_dofs);
    // P's free rows and columns, renumbered to slots (increasing with the global index, so the
    // rows come in order and their columns stay sorted).
    level->P.resize(slots.free, coarse.free);
    level->P.reserve(P.nonZeros());
    for (int gf = 0; gf < s.dofs.count; ++gf) {
      if (s.dofs.on_boundary[gf]) continue;
      level->P.startVec(slots.slot[gf]);
      for (RowMatrix::InnerIterator it(P, gf); it; ++it)
        if (!h.last_dofs.on_boundary[it.col()]) level->P.insertBack(slots.slot[gf], coarse.slot[it.col()]) = it.value();
    }
    level->P.finalize();
    const Eigen::VectorXd prolongated = P * h.last_coefficients;  // the coarse solution in the fine space
    for (int gi = 0; gi < s.dofs.count; ++gi)
      if (!s.dofs.on_boundary[gi]) uI(slots.slot[gi]) = prolongated(gi);
    level->inverse_diagonal = Eigen::VectorXd(level->K.diagonal()).cwiseInverse();
    h.levels.push_back(std::move(level));
    s.cg_iterations = h.conjugate_gradients(F, uI, s.residual);
  }
  s.coefficients.resize(s.dofs.count);
  for (int gi = 0; gi < s.dofs.count; ++gi)
    s.coefficients(gi) = s.dofs.on_boundary[gi] ? uB(slots.slot[gi]) : uI(slots.slot[gi]);
  h.last_mp = mp;
  h.last_dofs = s.dofs;
  h.last_coefficients = s.coefficients;
  return s;
}

PoissonSolution solve_poisson(const Multipatch& mp, const ScalarField& f, const ScalarField& g) {
  return PoissonHierarchy(f, g).solve(mp);
}

double evaluate(const Multipatch& mp, const PoissonSolution& s, int patch, const Eigen::Vector3d& uvw) {
  const VolumeBasisAt B = volume_basis_at(mp.patches.at(patch), uvw);
  double u = 0;
  for (size_t a = 0; a < B.local.size(); ++a) u += B.values(a) * s.coefficients(s.dofs.global[patch][B.local[a]]);
  return u;
}

}  // namespace ballmap
