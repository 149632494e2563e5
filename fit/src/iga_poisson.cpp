// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/fit/iga_poisson.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/CholmodSupport>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SparseCore>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "ballmap/fit/gauss_legendre.h"
#include "ballmap/fit/iga_basis.h"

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

// The lower triangle (row >= column) of the free-free stiffness pattern, all zeros: functions of
// a patch whose indices differ by at most p_d in every direction (a superset of those sharing an
// element).
Eigen::SparseMatrix<double> free_pattern(const Multipatch& mp, const MultipatchDofs& dofs, const DofSlots& slots) {
  std::vector<std::vector<int>> rows(slots.free);  // by column
  for (size_t pi = 0; pi < mp.patches.size(); ++pi) {
    const TensorVolume& V = mp.patches[pi];
    const std::array<int, 3> n{V.count(0), V.count(1), V.count(2)};
    const std::array<int, 3> p{V.bases[0].degree(), V.bases[1].degree(), V.bases[2].degree()};
    for (int k = 0; k < n[2]; ++k)
      for (int j = 0; j < n[1]; ++j)
        for (int i = 0; i < n[0]; ++i) {
          const int gc = dofs.global[pi][V.index(i, j, k)];
          if (dofs.on_boundary[gc]) continue;
          const int c = slots.slot[gc];
          for (int kk = std::max(0, k - p[2]); kk <= std::min(n[2] - 1, k + p[2]); ++kk)
            for (int jj = std::max(0, j - p[1]); jj <= std::min(n[1] - 1, j + p[1]); ++jj)
              for (int ii = std::max(0, i - p[0]); ii <= std::min(n[0] - 1, i + p[0]); ++ii) {
                const int gr = dofs.global[pi][V.index(ii, jj, kk)];
                if (!dofs.on_boundary[gr] && slots.slot[gr] >= c) rows[c].push_back(slots.slot[gr]);
              }
        }
  }
  Eigen::VectorXi sizes(slots.free);
  for (int c = 0; c < slots.free; ++c) {
    std::sort(rows[c].begin(), rows[c].end());
    rows[c].erase(std::unique(rows[c].begin(), rows[c].end()), rows[c].end());
    sizes(c) = static_cast<int>(rows[c].size());
  }
  Eigen::SparseMatrix<double> K(slots.free, slots.free);
  K.reserve(sizes);
  for (int c = 0; c < slots.free; ++c)
    for (int r : rows[c]) K.insert(r, c) = 0;
  K.makeCompressed();
  return K;
}

struct ElementSystem {
  std::vector<int> local;  // nl control indices
  Eigen::MatrixXd K;       // nl by nl: ∫∇N_a·∇N_b
  Eigen::VectorXd F;       // nl: ∫f N_a
};

ElementSystem element_system(const TensorVolume& V, const ElementRules& R, const std::array<int, 3>& e, const ScalarField& f) {
  const std::array<int, 3> p{V.bases[0].degree(), V.bases[1].degree(), V.bases[2].degree()};
  const int nq = (p[0] + 1) * (p[1] + 1) * (p[2] + 1);  // Gauss points
  const int nl = nq;                                    // functions nonzero on the element
  ElementSystem es;
  es.F = Eigen::VectorXd::Zero(nl);
  // K = Σ_q dx_q G_qᵀ G_q as one product of the stacked 3nq by nl gradients (inner size 3nq).
  Eigen::MatrixXd G(3 * nq, nl), WG(3 * nq, nl);
  int q = 0;
  for (int c = 0; c <= p[2]; ++c)
    for (int b = 0; b <= p[1]; ++b)
      for (int a = 0; a <= p[0]; ++a, ++q) {
        const Eigen::Vector3d uvw(R.nodes[0][e[0]](a), R.nodes[1][e[1]](b), R.nodes[2][e[2]](c));
        const VolumeBasisAt B = volume_basis_at(V, uvw);
        if (q == 0) es.local = B.local;
        const double dx = R.weights[0][e[0]](a) * R.weights[1][e[1]](b) * R.weights[2][e[2]](c) *
                          std::abs(B.jacobian.determinant());
        G.middleRows<3>(3 * q) = B.gradients();
        WG.middleRows<3>(3 * q) = dx * G.middleRows<3>(3 * q);
        es.F += dx * f(B.point) * B.values;
      }
  es.K.noalias() = WG.transpose() * G;
  return es;
}

}  // namespace

PoissonSolution solve_poisson(const Multipatch& mp, const ScalarField& f, const ScalarField& g) {
  if (mp.patches.empty()) throw std::invalid_argument("Poisson: no patch");
  if (mp.boundary.empty()) throw std::invalid_argument("Poisson: no boundary side for the Dirichlet data");
  PoissonSolution s;
  s.dofs = number_dofs(mp);
  const DofSlots slots(s.dofs);
  s.boundary_dofs = slots.boundary;
  const Eigen::VectorXd uB = boundary_projection(mp, s.dofs, slots, g);

  Eigen::SparseMatrix<double> K = free_pattern(mp, s.dofs, slots);
  Eigen::VectorXd F = Eigen::VectorXd::Zero(slots.free);
  constexpr int kChunk = 512;  // elements computed in parallel, then summed in element order
  std::vector<ElementSystem> chunk(kChunk);
  for (size_t pi = 0; pi < mp.patches.size(); ++pi) {
    const TensorVolume& V = mp.patches[pi];
    const ElementRules R(V);
    const std::array<int, 3> ne{R.elements(0), R.elements(1), R.elements(2)};
    const int elements = ne[0] * ne[1] * ne[2];
    const std::vector<int>& global = s.dofs.global[pi];
    for (int first = 0; first < elements; first += kChunk) {
      const int m = std::min(kChunk, elements - first);
      tbb::parallel_for(tbb::blocked_range<int>(0, m), [&](const tbb::blocked_range<int>& range) {
        for (int i = range.begin(); i < range.end(); ++i) {
          const int e = first + i;
          chunk[i] = element_system(V, R, {e % ne[0], e / ne[0] % ne[1], e / (ne[0] * ne[1])}, f);
        }
      });
      for (int i = 0; i < m; ++i) {
        const ElementSystem& es = chunk[i];
        for (size_t a = 0; a < es.local.size(); ++a) {
          const int ga = global[es.local[a]];
          if (s.dofs.on_boundary[ga]) continue;
          const int ra = slots.slot[ga];
          F(ra) += es.F(a);
          for (size_t b = 0; b < es.local.size(); ++b) {
            const int gb = global[es.local[b]];
            if (s.dofs.on_boundary[gb])
              F(ra) -= es.K(a, b) * uB(slots.slot[gb]);
            else if (ra >= slots.slot[gb])
              K.coeffRef(ra, slots.slot[gb]) += es.K(a, b);
          }
        }
      }
    }
  }
  Eigen::VectorXd uI;
  if (slots.free > 0) {
    Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>, Eigen::Lower> cholesky(K);
    if (cholesky.info() != Eigen::Success) throw std::runtime_error("Poisson: the stiffness matrix is not positive definite");
    uI = cholesky.solve(F);
  }
  s.coefficients.resize(s.dofs.count);
  for (int gi = 0; gi < s.dofs.count; ++gi)
    s.coefficients(gi) = s.dofs.on_boundary[gi] ? uB(slots.slot[gi]) : uI(slots.slot[gi]);
  return s;
}

double evaluate(const Multipatch& mp, const PoissonSolution& s, int patch, const Eigen::Vector3d& uvw) {
  const VolumeBasisAt B = volume_basis_at(mp.patches.at(patch), uvw);
  double u = 0;
  for (size_t a = 0; a < B.local.size(); ++a) u += B.values(a) * s.coefficients(s.dofs.global[patch][B.local[a]]);
  return u;
}

}  // namespace ballmap
