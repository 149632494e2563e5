// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/fit/spline_untangle.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>

#include <ceres/gradient_problem.h>
#include <ceres/gradient_problem_solver.h>
#include <tbb/parallel_for.h>

#include <Eigen/LU>

#include "ballmap/core/foldover_free.h"
#include "ballmap/core/work_limit.h"
#include "ballmap/fit/gauss_legendre.h"
#include "ballmap/fit/jacobian_stats.h"
#include "ballmap/fit/multipatch_dofs.h"
#include "ballmap/fit/spline_quality.h"

namespace ballmap {

namespace {

constexpr double kTheta = 0.8;
constexpr double kBarrierEps = 0;  // E_0 is +∞ (a failed evaluation) unless every D > 0
constexpr int kMaxOuterIterations = 100;
constexpr int kPolishSolves = 3;  // solves after the first state with det J > 0 at every check point
constexpr int kMaxLbfgsIterations = 100;  // per solve: the uniform sample is checked after each
constexpr double kEnergyTolerance = 1e-3;
// A check point enters the energy where D <= kActiveBelow: folded, or close enough to fold when
// its neighbours are pushed.
constexpr double kActiveBelow = 0.05;
// A free boundary control point is tied to its fitted position by kAnchorWeight times the energy
// of an element's share of the ball per (its distance / h)², h the mean element's edge in the fit:
// moving it by h/10 costs about as much as an undistorted element.
constexpr double kAnchorWeight = 100;

// Nodes of one direction of a patch (ascending) and the basis functions nonzero there.
struct DirectionTable {
  std::vector<double> node, weight;  // nodes; weight: the Gauss weights (empty for the uniform sample)
  std::vector<int> first;            // nodes: index of the first nonzero function (span - p)
  std::vector<int> element;          // nodes: index of the element (knot span of nonzero length) holding the node
  std::vector<double> length;        // nodes: the length of that element
  Eigen::MatrixXd value, slope;      // p+1 by nodes: N and N' of functions first .. first + p
};

DirectionTable direction_table(const BSplineBasis& basis, std::vector<double> node, std::vector<double> weight) {
  DirectionTable t;
  t.node = std::move(node);
  t.weight = std::move(weight);
  const int p = basis.degree(), m = static_cast<int>(t.node.size());
  t.first.resize(m);
  t.element.resize(m);
  t.length.resize(m);
  const std::vector<double> b = basis.breakpoints();
  const int elements = static_cast<int>(b.size()) - 1;
  t.value.resize(p + 1, m);
  t.slope.resize(p + 1, m);
  for (int q = 0; q < m; ++q) {
    const int span = basis.span(t.node[q]);
    const Eigen::MatrixXd D = basis.derivatives(span, t.node[q], 1);
    t.first[q] = span - p;
    t.element[q] = std::clamp(static_cast<int>(std::upper_bound(b.begin(), b.end(), t.node[q]) - b.begin()) - 1, 0, elements - 1);
    t.length[q] = basis.knots()[span + 1] - basis.knots()[span];
    t.value.col(q) = D.row(0).transpose();
    t.slope.col(q) = D.row(1).transpose();
  }
  return t;
}

// The n Gauss nodes of every element of one direction, ascending, with their weights.
DirectionTable gauss_table(const BSplineBasis& basis, int n) {
  std::vector<double> node, weight;
  const std::vector<double> b = basis.breakpoints();
  for (size_t e = 0; e + 1 < b.size(); ++e) {
    Eigen::VectorXd x, w;
    gauss_legendre(n, b[e], b[e + 1], x, w);
    node.insert(node.end(), x.begin(), x.end());
    weight.insert(weight.end(), w.begin(), w.end());
  }
  return direction_table(basis, std::move(node), std::move(weight));
}

// det J at every node triple (i fastest) of the tables t of the volume with V's bases and control
// points C, by sum factorization: S·(i, b, c) = Σ_a (N, N')_a(u_i) P_abc, T··(i, j, c) = Σ_b ...,
// then the columns of J = Σ_c ....
std::vector<double> grid_dets(const TensorVolume& V, const Eigen::MatrixX3d& C, const std::array<DirectionTable, 3>& t) {
  const int nu = static_cast<int>(t[0].node.size()), nv = static_cast<int>(t[1].node.size());
  const int nw = static_cast<int>(t[2].node.size()), cv = V.count(1), cw = V.count(2);
  const int m0 = static_cast<int>(t[0].value.rows()), m1 = static_cast<int>(t[1].value.rows());
  const int m2 = static_cast<int>(t[2].value.rows());
  using Vectors = std::vector<Eigen::Vector3d>;
  Vectors S0(static_cast<size_t>(nu) * cv * cw), S1(S0.size());
  for (int c = 0; c < cw; ++c)
    for (int b = 0; b < cv; ++b)
      for (int i = 0; i < nu; ++i) {
        Eigen::Vector3d s0 = Eigen::Vector3d::Zero(), s1 = Eigen::Vector3d::Zero();
        for (int a = 0; a < m0; ++a) {
          const Eigen::Vector3d P = C.row(V.index(t[0].first[i] + a, b, c)).transpose();
          s0 += t[0].value(a, i) * P;
          s1 += t[0].slope(a, i) * P;
        }
        S0[i + static_cast<size_t>(nu) * (b + cv * c)] = s0, S1[i + static_cast<size_t>(nu) * (b + cv * c)] = s1;
      }
  Vectors T00(static_cast<size_t>(nu) * nv * cw), T01(T00.size()), T10(T00.size());
  for (int c = 0; c < cw; ++c)
    for (int j = 0; j < nv; ++j)
      for (int i = 0; i < nu; ++i) {
        Eigen::Vector3d t00 = Eigen::Vector3d::Zero(), t01 = t00, t10 = t00;
        for (int b = 0; b < m1; ++b) {
          const size_t s = i + static_cast<size_t>(nu) * (t[1].first[j] + b + cv * c);
          t00 += t[1].value(b, j) * S0[s];
          t01 += t[1].slope(b, j) * S0[s];
          t10 += t[1].value(b, j) * S1[s];
        }
        const size_t r = i + static_cast<size_t>(nu) * (j + static_cast<size_t>(nv) * c);
        T00[r] = t00, T01[r] = t01, T10[r] = t10;
      }
  std::vector<double> det(static_cast<size_t>(nu) * nv * nw);
  for (int k = 0; k < nw; ++k)
    for (int j = 0; j < nv; ++j)
      for (int i = 0; i < nu; ++i) {
        Eigen::Matrix3d J = Eigen::Matrix3d::Zero();
        for (int c = 0; c < m2; ++c) {
          const size_t r = i + static_cast<size_t>(nu) * (j + static_cast<size_t>(nv) * (t[2].first[k] + c));
          J.col(0) += t[2].value(c, k) * T10[r];
          J.col(1) += t[2].value(c, k) * T01[r];
          J.col(2) += t[2].slope(c, k) * T00[r];
        }
        det[i + static_cast<size_t>(nu) * (j + static_cast<size_t>(nv) * k)] = J.determinant();
      }
  return det;
}

// The gradients ∇N = (N'_a N_b N_c, N_a N'_b N_c, N_a N_b N'_c) of the (p+1)³ functions nonzero at
// node (i, j, k) of the tables t, a fastest, with their control indices in V:
// J = Σ P_abc ∇N_abcᵀ there.
void node_gradients(const TensorVolume& V, const std::array<DirectionTable, 3>& t, int i, int j, int k,
                    std::vector<Eigen::Vector3d>& gradient, std::vector<int>& control) {
  const int m0 = static_cast<int>(t[0].value.rows()), m1 = static_cast<int>(t[1].value.rows());
  const int m2 = static_cast<int>(t[2].value.rows());
  gradient.clear();
  control.clear();
  for (int c = 0; c < m2; ++c)
    for (int b = 0; b < m1; ++b)
      for (int a = 0; a < m0; ++a) {
        const double Na = t[0].value(a, i), Nb = t[1].value(b, j), Nc = t[2].value(c, k);
        gradient.emplace_back(t[0].slope(a, i) * Nb * Nc, Na * t[1].slope(b, j) * Nc, Na * Nb * t[2].slope(c, k));
        control.push_back(V.index(t[0].first[i] + a, t[1].first[j] + b, t[2].first[k] + c));
      }
}

// A tensor grid of points of one patch where det J is checked (spline_quality's Gauss points or
// its uniform sample) and which of them are in the energy.
struct CheckGrid {
  std::array<DirectionTable, 3> dirs;
  std::vector<double> ball_det;  // points (u fastest): det J_ball
  std::vector<char> is_active;   // points: in the energy
  bool may_activate = true;      // false for Gauss points the energy already has
};

// A check point in the energy: its grid (0: Gauss, 1: uniform) and index there (u fastest), its
// J_ball⁻¹ c and its weight.
struct ActivePoint {
  int grid = 0, point = 0;
  Eigen::Matrix3d normalize;
  double weight = 0;
};

// One patch's Gauss points of the energy, u fastest (for_each_gauss_point order), its check
// grids with the points of them in the energy, and its unknowns.
struct PatchPoints {
  std::array<DirectionTable, 3> dirs;
  std::vector<Eigen::Matrix3d> normalize;  // points: J_ball⁻¹ c, so J = J_fit · normalize
  std::vector<double> weight;              // points: w_g det J_ball
  std::array<CheckGrid, 2> checks;         // spline_quality's Gauss points, its uniform sample
  std::vector<ActivePoint> active;         // the check points in the energy
  std::vector<int> free;                   // control index -> unknown (free dof) or -1 (fixed)
  std::array<int, 3> elements{};           // elements per direction
  std::vector<char> in_energy;             // elements (u fastest): some free function is nonzero there
};

// The element of patch P (u fastest) holding point q of check grid G.
int element_of(const PatchPoints& P, const CheckGrid& G, int q) {
  const int mu = static_cast<int>(G.dirs[0].node.size()), mv = static_cast<int>(G.dirs[1].node.size());
  return G.dirs[0].element[q % mu] +
         P.elements[0] * (G.dirs[1].element[(q / mu) % mv] + P.elements[1] * G.dirs[2].element[q / (mu * mv)]);
}

// E_ε of untangle_spline over the unknowns x (3 per free dof); the fixed control points are read
// from the patches.
class SplineEnergy {
 public:
  // anchor: 3 per unknown, the position a free boundary control point is tied to with weight
  // anchor_weight (NaN for the interior ones).
  SplineEnergy(const Multipatch& fit, const std::vector<PatchPoints>& points, int unknowns, int n,
               const std::vector<double>& anchor, double anchor_weight)
      : fit_(fit), points_(points), unknowns_(unknowns), n_(n), anchor_(anchor), anchor_weight_(anchor_weight) {}

  int num_parameters() const { return 3 * unknowns_; }
  // The points at which J_fit was evaluated so far (energy terms, det_stats, check points): the
  // work of this energy, a measure of time that does not depend on the machine.
  long work() const { return work_; }

  // For every element of patch p, in order: J_fit at its n³ Gauss points by sum factorization over
  // the tensor-product basis, then f(g, J, G) at each (g: point index, J = J_fit · normalize) which
  // may set G = dE/dJ_fit (3 by 3; zero if not set); with grad non-null (controls by 3) the G are
  // pulled back to the controls, grad += Σ_g G ∇N_a, by the same factorization transposed.
  template <class F>
  void for_each_element(int p, const Eigen::MatrixX3d& controls, Eigen::MatrixX3d* grad, F&& f) const {
    const PatchPoints& P = points_[p];
    const TensorVolume& V = fit_.patches[p];
    const DirectionTable &tu = P.dirs[0], &tv = P.dirs[1], &tw = P.dirs[2];
    const int n = n_, m0 = static_cast<int>(tu.value.rows()), m1 = static_cast<int>(tv.value.rows());
    const int m2 = static_cast<int>(tw.value.rows());
    const int nu = static_cast<int>(tu.node.size()), nv = static_cast<int>(tv.node.size());
    const int nw = static_cast<int>(tw.node.size());
    using Vectors = std::vector<Eigen::Vector3d>;
    Vectors local(m0 * m1 * m2), S0(n * m1 * m2), S1(n * m1 * m2), T00(n * n * m2), T01(n * n * m2), T10(n * n * m2);
    std::vector<Eigen::Matrix3d> G(n * n * n);
    for (int ek = 0; ek < nw; ek += n)
      for (int ej = 0; ej < nv; ej += n)
        for (int ei = 0; ei < nu; ei += n) {
          if (!P.in_energy[ei / n + P.elements[0] * (ej / n + P.elements[1] * (ek / n))]) continue;
          const int f0 = tu.first[ei], f1 = tv.first[ej], f2 = tw.first[ek];
          for (int c = 0; c < m2; ++c)
            for (int b = 0; b < m1; ++b)
              for (int a = 0; a < m0; ++a)
                local[a + m0 * (b + m1 * c)] = controls.row(V.index(f0 + a, f1 + b, f2 + c)).transpose();
          // S·(qi, b, c) = Σ_a (N, N')_a(u_qi) P_abc; T··(qi, qj, c) = Σ_b ...; J columns = Σ_c ...
          for (int c = 0; c < m2; ++c)
            for (int b = 0; b < m1; ++b)
              for (int qi = 0; qi < n; ++qi) {
                Eigen::Vector3d s0 = Eigen::Vector3d::Zero(), s1 = Eigen::Vector3d::Zero();
                for (int a = 0; a < m0; ++a) {
                  s0 += tu.value(a, ei + qi) * local[a + m0 * (b + m1 * c)];
                  s1 += tu.slope(a, ei + qi) * local[a + m0 * (b + m1 * c)];
                }
                S0[qi + n * (b + m1 * c)] = s0, S1[qi + n * (b + m1 * c)] = s1;
              }
          for (int c = 0; c < m2; ++c)
            for (int qj = 0; qj < n; ++qj)
              for (int qi = 0; qi < n; ++qi) {
                Eigen::Vector3d t00 = Eigen::Vector3d::Zero(), t01 = t00, t10 = t00;
                for (int b = 0; b < m1; ++b) {
                  const double nb = tv.value(b, ej + qj), db = tv.slope(b, ej + qj);
                  t00 += nb * S0[qi + n * (b + m1 * c)];
                  t01 += db * S0[qi + n * (b + m1 * c)];
                  t10 += nb * S1[qi + n * (b + m1 * c)];
                }
                const int t = qi + n * (qj + n * c);
                T00[t] = t00, T01[t] = t01, T10[t] = t10;
              }
          for (int qk = 0; qk < n; ++qk)
            for (int qj = 0; qj < n; ++qj)
              for (int qi = 0; qi < n; ++qi) {
                Eigen::Matrix3d J_fit = Eigen::Matrix3d::Zero();
                for (int c = 0; c < m2; ++c) {
                  const double nc = tw.value(c, ek + qk), dc = tw.slope(c, ek + qk);
                  const int t = qi + n * (qj + n * c);
                  J_fit.col(0) += nc * T10[t];
                  J_fit.col(1) += nc * T01[t];
                  J_fit.col(2) += dc * T00[t];
                }
                const int g = (ei + qi) + nu * ((ej + qj) + nv * (ek + qk));
                Eigen::Matrix3d& Gq = G[qi + n * (qj + n * qk)];
                Gq.setZero();
                f(g, J_fit * P.normalize[g], Gq);
              }
          if (!grad) continue;
          // The transpose: T··(qi, qj, c) = Σ_qk (N, N')_c(w_qk) G columns, S·(qi, b, c) = Σ_qj ..., then Σ_qi.
          for (int c = 0; c < m2; ++c)
            for (int qj = 0; qj < n; ++qj)
              for (int qi = 0; qi < n; ++qi) {
                Eigen::Vector3d t00 = Eigen::Vector3d::Zero(), t01 = t00, t10 = t00;
                for (int qk = 0; qk < n; ++qk) {
                  const double nc = tw.value(c, ek + qk), dc = tw.slope(c, ek + qk);
                  const Eigen::Matrix3d& Gq = G[qi + n * (qj + n * qk)];
                  t10 += nc * Gq.col(0);
                  t01 += nc * Gq.col(1);
                  t00 += dc * Gq.col(2);
                }
                const int t = qi + n * (qj + n * c);
                T00[t] = t00, T01[t] = t01, T10[t] = t10;
              }
          for (int c = 0; c < m2; ++c)
            for (int b = 0; b < m1; ++b)
              for (int qi = 0; qi < n; ++qi) {
                Eigen::Vector3d s0 = Eigen::Vector3d::Zero(), s1 = Eigen::Vector3d::Zero();
                for (int qj = 0; qj < n; ++qj) {
                  const double nb = tv.value(b, ej + qj), db = tv.slope(b, ej + qj);
                  const int t = qi + n * (qj + n * c);
                  s0 += nb * T00[t] + db * T01[t];
                  s1 += nb * T10[t];
                }
                S0[qi + n * (b + m1 * c)] = s0, S1[qi + n * (b + m1 * c)] = s1;
              }
          for (int c = 0; c < m2; ++c)
            for (int b = 0; b < m1; ++b)
              for (int a = 0; a < m0; ++a) {
                Eigen::Vector3d sum = Eigen::Vector3d::Zero();
                for (int qi = 0; qi < n; ++qi)
                  sum += tu.value(a, ei + qi) * S0[qi + n * (b + m1 * c)] + tu.slope(a, ei + qi) * S1[qi + n * (b + m1 * c)];
                grad->row(V.index(f0 + a, f1 + b, f2 + c)) += sum.transpose();
              }
        }
  }

  // f(A, J, G) at every active check point A of patch p (J = J_fit · A.normalize), which may set
  // G = dE/dJ_fit (zero if not set); with grad non-null grad += G ∇N_a for the functions there.
  template <class F>
  void for_each_active_point(int p, const Eigen::MatrixX3d& controls, Eigen::MatrixX3d* grad, F&& f) const {
    const PatchPoints& P = points_[p];
    const TensorVolume& V = fit_.patches[p];
    std::vector<Eigen::Vector3d> dN;
    std::vector<int> control;
    for (const ActivePoint& A : P.active) {
      const std::array<DirectionTable, 3>& t = P.checks[A.grid].dirs;
      const int mu = static_cast<int>(t[0].node.size()), mv = static_cast<int>(t[1].node.size());
      node_gradients(V, t, A.point % mu, (A.point / mu) % mv, A.point / (mu * mv), dN, control);
      Eigen::Matrix3d J_fit = Eigen::Matrix3d::Zero();
      for (size_t q = 0; q < dN.size(); ++q) J_fit += controls.row(control[q]).transpose() * dN[q].transpose();
      Eigen::Matrix3d G = Eigen::Matrix3d::Zero();
      f(A, J_fit * A.normalize, G);
      if (grad)
        for (size_t q = 0; q < dN.size(); ++q) grad->row(control[q]) += (G * dN[q]).transpose();
    }
  }

  // E_ε(x); with gradient non-null also dE/dx (overwritten). Patches run in parallel, each into
  // its own buffer, summed in patch order: the result does not depend on the scheduling.
  double evaluate(const double* x, double eps, double* gradient) const {
    const int n = static_cast<int>(points_.size());
    std::vector<double> energy(n, 0.0);
    std::vector<long> terms(n, 0);
    std::vector<Eigen::MatrixX3d> grad(gradient ? n : 0);
    tbb::parallel_for(0, n, [&](int p) {
      const PatchPoints& P = points_[p];
      if (gradient) grad[p].setZero(fit_.patches[p].control.rows(), 3);
      const Eigen::MatrixX3d C = controls(p, x);
      // Adds w E(J) for J = J_fit · normalize and sets dJ_fit = dE/dJ_fit.
      const auto term = [&](const Eigen::Matrix3d& J, const Eigen::Matrix3d& normalize, double w, Eigen::Matrix3d& dJ_fit) {
        Eigen::Matrix3d dJ;
        energy[p] += foldover_free_energy(J, kTheta, eps, w, gradient ? &dJ : nullptr);
        ++terms[p];
        if (gradient) dJ_fit = dJ * normalize.transpose();
      };
      for_each_element(p, C, gradient ? &grad[p] : nullptr, [&](int g, const Eigen::Matrix3d& J, Eigen::Matrix3d& dJ_fit) {
        term(J, P.normalize[g], P.weight[g], dJ_fit);
      });
      for_each_active_point(p, C, gradient ? &grad[p] : nullptr,
                            [&](const ActivePoint& A, const Eigen::Matrix3d& J, Eigen::Matrix3d& dJ_fit) {
                              term(J, A.normalize, A.weight, dJ_fit);
                            });
    });
    double total = 0;
    for (int p = 0; p < n; ++p) total += energy[p], work_ += terms[p];
    if (gradient) {
      std::fill(gradient, gradient + num_parameters(), 0.0);
      for (int p = 0; p < n; ++p)
        for (int a = 0; a < grad[p].rows(); ++a)
          if (points_[p].free[a] >= 0)
            for (int d = 0; d < 3; ++d) gradient[3 * points_[p].free[a] + d] += grad[p](a, d);
    }
    for (int i = 0; i < num_parameters(); ++i)
      if (!std::isnan(anchor_[i])) {
        total += anchor_weight_ * (x[i] - anchor_[i]) * (x[i] - anchor_[i]);
        if (gradient) gradient[i] += 2 * anchor_weight_ * (x[i] - anchor_[i]);
      }
    return total;
  }

  // The number of points of the energy (Gauss and active check points) with D <= 0 and the smallest D.
  std::pair<long, double> det_stats(const double* x) const {
    long nonpositive = 0;
    double min_det = std::numeric_limits<double>::infinity();
    const auto count = [&](const Eigen::Matrix3d& J) {
      ++work_;
      const double D = J.determinant();
      min_det = std::min(min_det, D);
      if (D <= 0) ++nonpositive;
    };
    for (int p = 0; p < static_cast<int>(points_.size()); ++p) {
      const Eigen::MatrixX3d C = controls(p, x);
      for_each_element(p, C, nullptr, [&](int, const Eigen::Matrix3d& J, Eigen::Matrix3d&) { count(J); });
      for_each_active_point(p, C, nullptr, [&](const ActivePoint&, const Eigen::Matrix3d& J, Eigen::Matrix3d&) { count(J); });
    }
    return {nonpositive, min_det};
  }

  // det J_fit at every point of check grid `grid` of every patch (patch by patch, u fastest), in
  // parallel: where det[p] is empty at all of them, else (det[p] then holds the state of the fixed
  // control points) at those in the box of the patch's energy elements, the others do not depend on x.
  void update_check_dets(const double* x, int grid, std::vector<std::vector<double>>& det) const {
    det.resize(points_.size());
    std::vector<long> evaluated(points_.size(), 0);
    tbb::parallel_for(0, static_cast<int>(points_.size()), [&](int p) {
      const PatchPoints& P = points_[p];
      const std::array<DirectionTable, 3>& t = P.checks[grid].dirs;
      if (det[p].empty()) {
        det[p] = grid_dets(fit_.patches[p], controls(p, x), t);
        evaluated[p] = static_cast<long>(det[p].size());
        return;
      }
      std::array<int, 3> lo{P.elements[0], P.elements[1], P.elements[2]}, hi{-1, -1, -1};
      for (int e = 0; e < static_cast<int>(P.in_energy.size()); ++e)
        if (P.in_energy[e]) {
          const int ijk[3] = {e % P.elements[0], (e / P.elements[0]) % P.elements[1], e / (P.elements[0] * P.elements[1])};
          for (int d = 0; d < 3; ++d) lo[d] = std::min(lo[d], ijk[d]), hi[d] = std::max(hi[d], ijk[d]);
        }
      if (hi[0] < 0) return;
      std::array<DirectionTable, 3> box;
      std::array<int, 3> offset{};
      for (int d = 0; d < 3; ++d) {
        const std::vector<int>& element = t[d].element;
        const int q0 = static_cast<int>(std::lower_bound(element.begin(), element.end(), lo[d]) - element.begin());
        const int q1 = static_cast<int>(std::upper_bound(element.begin(), element.end(), hi[d]) - element.begin());
        offset[d] = q0;
        box[d].node.assign(t[d].node.begin() + q0, t[d].node.begin() + q1);
        box[d].first.assign(t[d].first.begin() + q0, t[d].first.begin() + q1);
        box[d].value = t[d].value.middleCols(q0, q1 - q0);
        box[d].slope = t[d].slope.middleCols(q0, q1 - q0);
      }
      const std::vector<double> sub = grid_dets(fit_.patches[p], controls(p, x), box);
      evaluated[p] = static_cast<long>(sub.size());
      const size_t mu = t[0].node.size(), mv = t[1].node.size();
      const size_t bu = box[0].node.size(), bv = box[1].node.size(), bw = box[2].node.size();
      for (size_t k = 0; k < bw; ++k)
        for (size_t j = 0; j < bv; ++j)
          for (size_t i = 0; i < bu; ++i)
            det[p][(i + offset[0]) + mu * ((j + offset[1]) + mv * (k + offset[2]))] = sub[i + bu * (j + bv * k)];
    });
    for (const long e : evaluated) work_ += e;
  }

 private:
  // Patch p's control points (controls by 3): the fixed ones from the patch, the free ones from x.
  Eigen::MatrixX3d controls(int p, const double* x) const {
    Eigen::MatrixX3d C = fit_.patches[p].control;
    for (int a = 0; a < C.rows(); ++a)
      if (const int f = points_[p].free[a]; f >= 0) C.row(a) << x[3 * f], x[3 * f + 1], x[3 * f + 2];
    return C;
  }

  const Multipatch& fit_;
  const std::vector<PatchPoints>& points_;
  int unknowns_, n_;
  const std::vector<double>& anchor_;
  double anchor_weight_;
  mutable long work_ = 0;
};

// E_ε as a Ceres first-order function; a non-finite value is a failed evaluation (the line
// search steps back).
class CeresSplineEnergy final : public ceres::FirstOrderFunction {
 public:
  CeresSplineEnergy(const SplineEnergy& energy, double eps) : energy_(energy), eps_(eps) {}
  bool Evaluate(const double* x, double* cost, double* gradient) const override {
    *cost = energy_.evaluate(x, eps_, gradient);
    return std::isfinite(*cost);
  }
  int NumParameters() const override { return energy_.num_parameters(); }

 private:
  const SplineEnergy& energy_;
  double eps_;
};

// One L-BFGS solve of E_ε from x (at most kMaxLbfgsIterations iterations, and ended after the
// iteration at which energy.work() reaches work_limit); returns its iterations.
int lbfgs_solve(const SplineEnergy& energy, double eps, double* x, long work_limit) {
  const ceres::GradientProblem problem(new CeresSplineEnergy(energy, eps));
  WorkLimit<SplineEnergy> limit(energy, work_limit);
  ceres::GradientProblemSolver::Options o;
  o.line_search_direction_type = ceres::LBFGS;
  o.use_approximate_eigenvalue_bfgs_scaling = true;
  o.max_num_iterations = kMaxLbfgsIterations;
  o.callbacks.push_back(&limit);
  o.logging_type = ceres::SILENT;
  ceres::GradientProblemSolver::Summary summary;
  ceres::Solve(o, problem, x, &summary);
  return static_cast<int>(summary.iterations.size());
}

bool same_bases(const TensorVolume& a, const TensorVolume& b) {
  for (int d = 0; d < 3; ++d)
    if (a.bases[d].degree() != b.bases[d].degree() || a.bases[d].knots() != b.bases[d].knots()) return false;
  return true;
}

// The energy's Gauss points of fit (p + 1 per element direction) with their normalized ball
// Jacobians, its check grids (n Gauss points per element direction, m uniform points per patch
// direction; none active yet), its dofs, and the unknowns of the current round (choose_unknowns):
// x, 3 per unknown, with the ties of the free boundary control points.
struct UntangleSetup {
  std::vector<PatchPoints> points;
  int n = 0;          // the energy's Gauss points per element direction
  double cube = 0;    // c³: D = det J_fit c³ / det J_ball
  MultipatchDofs dofs;
  int unknowns = 0;
  std::vector<double> x;
  std::vector<double> anchor;  // 3 per unknown: a free boundary control point's fitted position, NaN inside
  double anchor_weight = 0;    // kAnchorWeight times an element's share of V_ball over h², h = cbrt(V_fit / elements)
};

UntangleSetup untangle_setup(const Multipatch& fit, const Multipatch& ball, int n, int m) {
  const int n_patches = static_cast<int>(fit.patches.size());
  if (n_patches == 0 || ball.patches.size() != fit.patches.size())
    throw std::invalid_argument("untangle spline: the fit and the ball layout have different patch counts");
  for (int p = 0; p < n_patches; ++p)
    if (!same_bases(fit.patches[p], ball.patches[p]))
      throw std::invalid_argument("untangle spline: patch " + std::to_string(p) + " of the fit and the ball differ in bases");
  // The defaults of spline_quality: 3p/2 + 1 Gauss points per element, 8 uniform points per element + 1.
  const BSplineBasis& b0 = fit.patches[0].bases[0];
  if (n <= 0) n = (3 * b0.degree()) / 2 + 1;
  if (m <= 0) m = 8 * static_cast<int>(b0.breakpoints().size() - 1) + 1;
  UntangleSetup s;
  for (const BSplineBasis& b : fit.patches[0].bases) s.n = std::max(s.n, b.degree() + 1);
  s.dofs = number_dofs(fit);
  s.points.resize(n_patches);
  double volume_ball = 0, volume_fit = 0;
  for (int p = 0; p < n_patches; ++p) {
    PatchPoints& P = s.points[p];
    for (int d = 0; d < 3; ++d) {
      P.dirs[d] = gauss_table(fit.patches[p].bases[d], s.n);
      P.elements[d] = static_cast<int>(P.dirs[d].node.size()) / s.n;
    }
    for (size_t k = 0; k < P.dirs[2].node.size(); ++k)
      for (size_t j = 0; j < P.dirs[1].node.size(); ++j)
        for (size_t i = 0; i < P.dirs[0].node.size(); ++i) {
          const Eigen::Vector3d uvw(P.dirs[0].node[i], P.dirs[1].node[j], P.dirs[2].node[k]);
          const double w = P.dirs[0].weight[i] * P.dirs[1].weight[j] * P.dirs[2].weight[k];
          const Eigen::Matrix3d J_ball = ball.patches[p].jacobian(uvw);
          const double det_ball = J_ball.determinant();
          if (!(det_ball > 0))
            throw std::invalid_argument("untangle spline: det J of the ball layout <= 0 at a Gauss point of patch " +
                                        std::to_string(p));
          P.normalize.push_back(J_ball.inverse());
          P.weight.push_back(w * det_ball);
          volume_ball += w * det_ball;
          volume_fit += w * fit.patches[p].jacobian(uvw).determinant();
        }
    for (int d = 0; d < 3; ++d) {
      const BSplineBasis& basis = fit.patches[p].bases[d];
      P.checks[0].dirs[d] = gauss_table(basis, n);
      P.checks[1].dirs[d] = direction_table(basis, uniform_sample_parameters(basis, m), {});
    }
    P.checks[0].may_activate = n != s.n;
    for (CheckGrid& G : P.checks) {
      G.ball_det = grid_dets(ball.patches[p], ball.patches[p].control, G.dirs);
      G.is_active.assign(G.ball_det.size(), 0);
    }
  }
  if (!(volume_fit > 0)) throw std::invalid_argument("untangle spline: the fit has no positive volume");
  const double c = std::cbrt(volume_ball / volume_fit);
  double elements = 0;
  for (const PatchPoints& P : s.points) elements += static_cast<double>(P.elements[0]) * P.elements[1] * P.elements[2];
  s.anchor_weight = kAnchorWeight * (volume_ball / elements) / std::pow(volume_fit / elements, 2.0 / 3.0);
  s.cube = c * c * c;
  for (PatchPoints& P : s.points)
    for (Eigen::Matrix3d& A : P.normalize) A *= c;
  return s;
}

// Makes the global dofs marked in movable (global order; boundary ones only with boundary) the
// unknowns, in global order, with x from their first copies in work and the boundary ones
// anchored at their first copies in fit, puts into the energy the elements where one of their
// functions is nonzero (the others' terms do not depend on x) and empties the active sets.
void choose_unknowns(UntangleSetup& s, const Multipatch& fit, const Multipatch& work, const std::vector<char>& movable,
                     bool boundary) {
  std::vector<int> unknown(s.dofs.count, -1);  // global dof -> unknown
  s.unknowns = 0;
  for (int g = 0; g < s.dofs.count; ++g)
    if (movable[g] && (boundary || !s.dofs.on_boundary[g])) unknown[g] = s.unknowns++;
  s.x.assign(3 * s.unknowns, 0.0);
  s.anchor.assign(3 * s.unknowns, std::numeric_limits<double>::quiet_NaN());
  for (int p = static_cast<int>(s.points.size()) - 1; p >= 0; --p) {  // backwards: the first copy is written last
    PatchPoints& P = s.points[p];
    const TensorVolume& V = work.patches[p];
    P.free.resize(V.control.rows());
    for (int a = 0; a < static_cast<int>(P.free.size()); ++a)
      if ((P.free[a] = unknown[s.dofs.global[p][a]]) >= 0)
        for (int d = 0; d < 3; ++d) {
          s.x[3 * P.free[a] + d] = V.control(a, d);
          if (s.dofs.on_boundary[s.dofs.global[p][a]]) s.anchor[3 * P.free[a] + d] = fit.patches[p].control(a, d);
        }
    P.in_energy.assign(static_cast<size_t>(P.elements[0]) * P.elements[1] * P.elements[2], 0);
    const int p0 = V.bases[0].degree(), p1 = V.bases[1].degree(), p2 = V.bases[2].degree();
    for (int ek = 0; ek < P.elements[2]; ++ek)
      for (int ej = 0; ej < P.elements[1]; ++ej)
        for (int ei = 0; ei < P.elements[0]; ++ei) {
          const int f0 = P.dirs[0].first[ei * s.n], f1 = P.dirs[1].first[ej * s.n], f2 = P.dirs[2].first[ek * s.n];
          bool any = false;
          for (int c = 0; c <= p2 && !any; ++c)
            for (int b = 0; b <= p1 && !any; ++b)
              for (int a = 0; a <= p0 && !any; ++a) any = P.free[V.index(f0 + a, f1 + b, f2 + c)] >= 0;
          P.in_energy[ei + P.elements[0] * (ej + P.elements[1] * ek)] = any;
        }
    P.active.clear();
    for (CheckGrid& G : P.checks) std::fill(G.is_active.begin(), G.is_active.end(), 0);
  }
}

// The global dofs whose functions are nonzero on an element within `rings` elements (in its
// patch's element grid) of an element holding a check point with D <= level (level 0: det J_fit
// <= 0; det: update_check_dets of both grids) where det J_ball > 0.
std::vector<char> near_low(const UntangleSetup& s, const Multipatch& work,
                           const std::array<std::vector<std::vector<double>>, 2>& det, int rings, double level) {
  std::vector<char> movable(s.dofs.count, 0);
  for (size_t p = 0; p < s.points.size(); ++p) {
    const PatchPoints& P = s.points[p];
    const TensorVolume& V = work.patches[p];
    std::vector<char> folded(P.in_energy.size(), 0);
    for (int grid = 0; grid < 2; ++grid)
      for (size_t q = 0; q < det[grid][p].size(); ++q)
        if (const double b = P.checks[grid].ball_det[q]; b > 0 && det[grid][p][q] * s.cube <= level * b)
          folded[element_of(P, P.checks[grid], static_cast<int>(q))] = 1;
    const int ne0 = P.elements[0], ne1 = P.elements[1], ne2 = P.elements[2];
    for (int ek = 0; ek < ne2; ++ek)
      for (int ej = 0; ej < ne1; ++ej)
        for (int ei = 0; ei < ne0; ++ei) {
          if (!folded[ei + ne0 * (ej + ne1 * ek)]) continue;
          // The functions nonzero on the elements of the box around it.
          const int lo[3] = {std::max(ei - rings, 0), std::max(ej - rings, 0), std::max(ek - rings, 0)};
          const int hi[3] = {std::min(ei + rings, ne0 - 1), std::min(ej + rings, ne1 - 1), std::min(ek + rings, ne2 - 1)};
          for (int c = P.dirs[2].first[lo[2] * s.n]; c <= P.dirs[2].first[hi[2] * s.n] + V.bases[2].degree(); ++c)
            for (int b = P.dirs[1].first[lo[1] * s.n]; b <= P.dirs[1].first[hi[1] * s.n] + V.bases[1].degree(); ++b)
              for (int a = P.dirs[0].first[lo[0] * s.n]; a <= P.dirs[0].first[hi[0] * s.n] + V.bases[0].degree(); ++a)
                movable[s.dofs.global[p][V.index(a, b, c)]] = 1;
        }
  }
  return movable;
}

// Puts point `point` of check grid `grid` of patch p into the energy with normalize = J_ball⁻¹ c
// and the weight of a mean energy Gauss point of its element (its parameter volume / n³) times
// det J_ball.
void activate(UntangleSetup& s, const Multipatch& ball, int p, int grid, int point) {
  CheckGrid& G = s.points[p].checks[grid];
  const int mu = static_cast<int>(G.dirs[0].node.size()), mv = static_cast<int>(G.dirs[1].node.size());
  const int ijk[3] = {point % mu, (point / mu) % mv, point / (mu * mv)};
  Eigen::Vector3d uvw;
  double volume = 1;
  for (int d = 0; d < 3; ++d) {
    uvw(d) = G.dirs[d].node[ijk[d]];
    volume *= G.dirs[d].length[ijk[d]] / s.n;
  }
  const Eigen::Matrix3d J_ball = ball.patches[p].jacobian(uvw);
  s.points[p].active.push_back({grid, point, J_ball.inverse() * std::cbrt(s.cube), volume * J_ball.determinant()});
  G.is_active[point] = 1;
}

// The points of check grid `grid` with det J_fit <= 0 (det: update_check_dets) and the smallest D there
// (where det J_ball > 0).
std::pair<long, double> check_stats(const UntangleSetup& s, int grid, const std::vector<std::vector<double>>& det) {
  long nonpositive = 0;
  double min_det = std::numeric_limits<double>::infinity();
  for (size_t p = 0; p < det.size(); ++p)
    for (size_t q = 0; q < det[p].size(); ++q) {
      if (det[p][q] <= 0) ++nonpositive;
      if (const double b = s.points[p].checks[grid].ball_det[q]; b > 0) min_det = std::min(min_det, det[p][q] * s.cube / b);
    }
  return {nonpositive, min_det};
}

// Puts into the energy the points of check grid `grid` (det: update_check_dets) not in it yet where
// det J_ball > 0 and D <= level, on the elements of the energy; returns how many.
long activate_low(UntangleSetup& s, const Multipatch& ball, int grid, const std::vector<std::vector<double>>& det,
                  double level = kActiveBelow) {
  long added = 0;
  for (size_t p = 0; p < det.size(); ++p) {
    const PatchPoints& P = s.points[p];
    const CheckGrid& G = P.checks[grid];
    if (!G.may_activate) continue;
    for (size_t q = 0; q < det[p].size(); ++q)
      if (G.ball_det[q] > 0 && !G.is_active[q] && det[p][q] * s.cube <= level * G.ball_det[q] &&
          P.in_energy[element_of(P, G, static_cast<int>(q))]) {
        activate(s, ball, static_cast<int>(p), grid, static_cast<int>(q));
        ++added;
      }
  }
  return added;
}

// activate_low on both check grids (det: update_check_dets of each); returns how many joined.
long activate_low(UntangleSetup& s, const Multipatch& ball, const std::array<std::vector<std::vector<double>>, 2>& det,
                  double level) {
  return activate_low(s, ball, 0, det[0], level) + activate_low(s, ball, 1, det[1], level);
}

// net with its control points that are unknowns of points (PatchPoints::free) at x.
Multipatch with_unknowns(Multipatch net, const std::vector<PatchPoints>& points, const std::vector<double>& x) {
  for (size_t p = 0; p < points.size(); ++p)
    for (int a = 0; a < static_cast<int>(points[p].free.size()); ++a)
      if (points[p].free[a] >= 0)
        for (int d = 0; d < 3; ++d) net.patches[p].control(a, d) = x[3 * points[p].free[a] + d];
  return net;
}

// Puts into the energy every point of the uniform check grid on a boundary side of ball (the
// sphere) on the elements of the energy, where det J_ball > 0: when boundary control points move,
// det J there is no longer tied to the Gauss points below it.
void activate_boundary_sides(UntangleSetup& s, const Multipatch& ball) {
  for (const PatchSide& b : ball.boundary) {
    const PatchPoints& P = s.points[b.patch];
    const CheckGrid& G = P.checks[1];
    const int d = side_direction(b.side);
    const int m[3] = {static_cast<int>(G.dirs[0].node.size()), static_cast<int>(G.dirs[1].node.size()),
                      static_cast<int>(G.dirs[2].node.size())};
    const int e = (d + 1) % 3, f = (d + 2) % 3;
    for (int j = 0; j < m[f]; ++j)
      for (int i = 0; i < m[e]; ++i) {
        int ijk[3];
        ijk[d] = side_at_end(b.side) ? m[d] - 1 : 0, ijk[e] = i, ijk[f] = j;
        const int q = ijk[0] + m[0] * (ijk[1] + m[1] * ijk[2]);
        if (G.ball_det[q] > 0 && !G.is_active[q] && P.in_energy[element_of(P, G, q)]) activate(s, ball, b.patch, 1, q);
      }
  }
}

// det J_fit on both check grids at x (update_check_dets), their folded points and smallest D.
void measure_checks(const UntangleSetup& s, const SplineEnergy& energy, const double* x,
                    std::array<std::vector<std::vector<double>>, 2>& det, long& gauss_bad, double& gauss_min,
                    long& uniform_bad, double& uniform_min) {
  for (int grid = 0; grid < 2; ++grid) energy.update_check_dets(x, grid, det[grid]);
  std::tie(gauss_bad, gauss_min) = check_stats(s, 0, det[0]);
  std::tie(uniform_bad, uniform_min) = check_stats(s, 1, det[1]);
}

}  // namespace

double spline_untangle_energy(const Multipatch& fit, const Multipatch& ball, double eps, int uniform_points_per_direction,
                              Eigen::VectorXd* gradient) {
  UntangleSetup s = untangle_setup(fit, ball, 0, std::max(uniform_points_per_direction, 2));
  choose_unknowns(s, fit, fit, std::vector<char>(s.dofs.count, 1), false);
  if (uniform_points_per_direction > 0)
    for (int p = 0; p < static_cast<int>(s.points.size()); ++p)
      for (int q = 0; q < static_cast<int>(s.points[p].checks[1].ball_det.size()); ++q)
        if (s.points[p].checks[1].ball_det[q] > 0) activate(s, ball, p, 1, q);
  const SplineEnergy energy(fit, s.points, s.unknowns, s.n, s.anchor, s.anchor_weight);
  if (gradient) gradient->resize(energy.num_parameters());
  return energy.evaluate(s.x.data(), eps, gradient ? gradient->data() : nullptr);
}

SplineUntangleResult untangle_spline(Multipatch& fit, const Multipatch& ball, int gauss_points_per_direction,
                                     int uniform_points_per_direction, long work_limit) {
  const auto start = std::chrono::steady_clock::now();
  const auto seconds = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  UntangleSetup setup = untangle_setup(fit, ball, gauss_points_per_direction, uniform_points_per_direction);
  const std::vector<PatchPoints>& points = setup.points;
  std::vector<double>& x = setup.x;
  SplineUntangleResult r;
  for (const PatchPoints& P : points) {
    r.points += static_cast<long>(P.checks[0].ball_det.size());
    r.uniform_points += static_cast<long>(P.checks[1].ball_det.size());
  }
  Multipatch work = fit;  // the fixed control points of a round and, after it, the state the next starts from
  // det J_fit on both check grids at x (energy: the round's, it reads the fixed points from work).
  std::array<std::vector<std::vector<double>>, 2> det;
  const auto measure = [&](const SplineEnergy& energy, long& gauss_bad, double& gauss_min, long& uniform_bad,
                           double& uniform_min) {
    measure_checks(setup, energy, x.data(), det, gauss_bad, gauss_min, uniform_bad, uniform_min);
  };
  choose_unknowns(setup, fit, work, std::vector<char>(setup.dofs.count, 1), false);
  const int interior = setup.unknowns;
  {
    const SplineEnergy all(work, points, setup.unknowns, setup.n, setup.anchor, setup.anchor_weight);
    measure(all, r.nonpositive_before, r.min_det_before, r.uniform_nonpositive_before, r.min_uniform_det_before);
    r.work = all.work();
  }
  r.nonpositive_after = r.nonpositive_before, r.min_det_after = r.min_det_before;
  r.uniform_nonpositive_after = r.uniform_nonpositive_before, r.min_uniform_det_after = r.min_uniform_det_before;
  const long bad_before = r.nonpositive_before + r.uniform_nonpositive_before;
  if (bad_before == 0 || interior == 0) {
    r.success = bad_before == 0;
    r.seconds = seconds();
    return r;
  }

  // Rounds on growing neighbourhoods of the folds: the control points whose functions are nonzero
  // within `rings` elements of a folded check point are free, the rest of the net stays; the
  // boundary ones too (anchored) after the first round, for the folds that come with the fitted
  // boundary surface. A round whose unknowns are the last round's is skipped. Each round runs an ε
  // continuation (as flipfix's run_schedule with Garanzha et al.'s rule) over the Gauss points of
  // the elements it can change and an active set of check points there: after every solve both
  // check grids are evaluated and their new low points join the energy. A round ends at success,
  // at convergence, or after kStallSolves solves without progress.
  struct Round {
    int rings;
    bool boundary;
  };
  constexpr Round kRounds[] = {{1, false}, {1, true}, {2, true}, {4, true}};
  constexpr int kStallSolves = 10;
  std::vector<char> last_unknowns;  // global dofs: unknown in the last round
  long best_bad = bad_before;
  Multipatch best_net = fit;  // the state with the fewest folded check points (the latest of equals)
  // Garanzha et al.'s first ε: a fifth of the deepest fold's D, so a nearly valid fit starts close
  // to the barrier instead of being smoothed away.
  const auto first_eps = [](double d_min) { return std::sqrt(1e-12 + 0.04 * std::pow(std::min(d_min, 0.0), 2)); };
  double eps = 0;  // ε of the continuation; 0 before the first round
  for (const Round& round : kRounds) {
    if (best_bad == 0 || r.work >= work_limit) break;
    // Half the work left, the last round all of it.
    const long round_work = &round == &kRounds[std::size(kRounds) - 1] ? work_limit - r.work : (work_limit - r.work) / 2;
    std::vector<char> movable = near_low(setup, work, det, round.rings, 0);
    for (int g = 0; g < setup.dofs.count; ++g) movable[g] = movable[g] && (round.boundary || !setup.dofs.on_boundary[g]);
    if (movable == last_unknowns) continue;
    last_unknowns = movable;
    ++r.rounds;
    choose_unknowns(setup, fit, work, movable, round.boundary);
    const SplineEnergy energy(work, points, setup.unknowns, setup.n, setup.anchor, setup.anchor_weight);
    r.free_control_points = setup.unknowns;
    activate_low(setup, ball, det, kActiveBelow);
    if (round.boundary) activate_boundary_sides(setup, ball);
    // The round's state with the fewest folded check points (at first the state it starts from) and
    // the smallest D over the check points there and at the latest state.
    std::vector<double> round_best = x;
    long round_best_bad = std::numeric_limits<long>::max();
    double round_best_min = -std::numeric_limits<double>::infinity(), last_min = round_best_min;
    long energy_bad = 0;
    double energy_min = 0;
    std::tie(energy_bad, energy_min) = energy.det_stats(x.data());
    // The continuation goes on where the last round left it, unless the new elements bring a fold
    // that needs less.
    eps = eps > 0 ? std::min(eps, first_eps(energy_min)) : first_eps(energy_min);
    int valid_solves = 0;   // solves since the first state with det J > 0 at every check point
    int stalled_solves = 0;  // solves without progress
    long fewest_energy_bad = energy_bad;
    for (int solve = 0; solve < kMaxOuterIterations && energy.work() < round_work; ++solve) {
      const double e_before = energy.evaluate(x.data(), eps, nullptr);
      ++r.outer_iterations;
      r.lbfgs_iterations += lbfgs_solve(energy, eps, x.data(), round_work);
      const double e_after = energy.evaluate(x.data(), eps, nullptr);
      std::tie(energy_bad, energy_min) = energy.det_stats(x.data());
      const bool barrier = eps <= kBarrierEps;
      long gauss_bad = 0, uniform_bad = 0;
      double gauss_min = 0, uniform_min = 0;
      measure(energy, gauss_bad, gauss_min, uniform_bad, uniform_min);
      // Progress: fewer folded check points than the best state, or fewer folded points of the energy
      // than before in this round (deep folds unfold through states with more shallow ones).
      ++stalled_solves;
      if (energy_bad < fewest_energy_bad) fewest_energy_bad = energy_bad, stalled_solves = 0;
      last_min = std::min(gauss_min, uniform_min);
      if (gauss_bad + uniform_bad <= round_best_bad)
        round_best = x, round_best_bad = gauss_bad + uniform_bad, round_best_min = last_min;
      if (gauss_bad + uniform_bad <= best_bad) {
        if (gauss_bad + uniform_bad < best_bad) stalled_solves = 0;
        best_bad = gauss_bad + uniform_bad;
        best_net = with_unknowns(work, points, x);
        r.nonpositive_after = gauss_bad, r.min_det_after = gauss_min;
        r.uniform_nonpositive_after = uniform_bad, r.min_uniform_det_after = uniform_min;
      }
      // det J > 0 at every check point: a few more solves raise the smallest D (a solve that folds
      // some check point again is not kept, best is the latest valid state).
      if (best_bad == 0 && ++valid_solves > kPolishSolves) break;
      if (best_bad > 0 && stalled_solves >= kStallSolves) break;
      // The active set grows from states with every D of the energy > 0 only (during the continuation
      // the check grids fold and unfold with it); new folded points need a fresh ε.
      if (energy_bad == 0 && activate_low(setup, ball, det, kActiveBelow) > 0) {
        ++r.active_set_updates;
        std::tie(energy_bad, energy_min) = energy.det_stats(x.data());
        eps = energy_bad == 0 ? kBarrierEps : first_eps(energy_min);
        continue;
      }
      // No new low check point: converged at the barrier, or only check points with det J_ball <= 0 are folded.
      if (energy_bad == 0 && barrier && e_before - e_after <= kEnergyTolerance * e_after) break;
      eps = energy_bad == 0 ? kBarrierEps : garanzha_eps(eps, e_before, e_after, energy_min);
    }
    r.active_points = 0;
    for (const PatchPoints& P : points) r.active_points += static_cast<long>(P.active.size());
    // The next round starts from the latest state, which the continuation has brought closest to the
    // barrier (deep folds unfold through states with more shallow ones), unless the round's best
    // state has the larger smallest D; det there gives the next round's neighbourhood.
    if (last_min < round_best_min) {
      x = std::move(round_best);
      long gauss_bad = 0, uniform_bad = 0;
      double gauss_min = 0, uniform_min = 0;
      measure(energy, gauss_bad, gauss_min, uniform_bad, uniform_min);
    }
    work = with_unknowns(work, points, x);
    r.work += energy.work();
  }
  r.success = best_bad == 0;
  if (best_bad < bad_before) {
    work = std::move(best_net);
    std::vector<char> seen(setup.dofs.count, 0);
    for (size_t p = 0; p < fit.patches.size(); ++p)
      for (int a = 0; a < fit.patches[p].control.rows(); ++a)
        if (const int g = setup.dofs.global[p][a]; setup.dofs.on_boundary[g] && !seen[g]) {
          seen[g] = 1;
          const double move = (work.patches[p].control.row(a) - fit.patches[p].control.row(a)).norm();
          r.boundary_moved += move > 0;
          r.boundary_max_move = std::max(r.boundary_max_move, move);
        }
    fit = std::move(work);
  }
  r.seconds = seconds();
  return r;
}

SplineImproveResult improve_spline(Multipatch& fit, const Multipatch& ball, double reference_volume, SplineQuality& quality,
                                   double below, long work_limit) {
  const auto start = std::chrono::steady_clock::now();
  const auto seconds = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  UntangleSetup setup = untangle_setup(fit, ball, 0, 0);
  const std::vector<PatchPoints>& points = setup.points;
  std::vector<double>& x = setup.x;
  SplineImproveResult r;
  std::array<std::vector<std::vector<double>>, 2> det;
  long gauss_bad = 0, uniform_bad = 0;
  double gauss_min = 0, uniform_min = 0;
  choose_unknowns(setup, fit, fit, std::vector<char>(setup.dofs.count, 1), false);
  {
    const SplineEnergy all(fit, points, setup.unknowns, setup.n, setup.anchor, setup.anchor_weight);
    measure_checks(setup, all, x.data(), det, gauss_bad, gauss_min, uniform_bad, uniform_min);
    r.work = all.work();
  }
  r.min_det_before = r.min_det_after = std::min(gauss_min, uniform_min);
  if (gauss_bad + uniform_bad > 0 || !(r.min_det_before <= below)) {
    r.seconds = seconds();
    return r;
  }
  r.min_scaled_before = r.min_scaled_after = std::min(quality.gauss.min_scaled, quality.uniform.min_scaled);
  // The interior control points near the low points, every low point of their elements in the
  // energy, the barrier (ε = 0) minimized from the valid fit.
  std::vector<char> movable = near_low(setup, fit, det, 1, below);
  choose_unknowns(setup, fit, fit, movable, false);
  r.free_control_points = setup.unknowns;
  if (setup.unknowns == 0) {
    r.seconds = seconds();
    return r;
  }
  const SplineEnergy energy(fit, points, setup.unknowns, setup.n, setup.anchor, setup.anchor_weight);
  activate_low(setup, ball, det, below);
  std::vector<double> valid = x;  // the latest state with det J > 0 at every check point
  double valid_min = r.min_det_before;
  while (r.work + energy.work() < work_limit) {
    const double e_before = energy.evaluate(x.data(), kBarrierEps, nullptr);
    lbfgs_solve(energy, kBarrierEps, x.data(), work_limit - r.work);
    ++r.solves;
    measure_checks(setup, energy, x.data(), det, gauss_bad, gauss_min, uniform_bad, uniform_min);
    if (gauss_bad + uniform_bad > 0) {
      // A check point outside the energy folded between its points: it joins, and the solve is undone.
      const long added = activate_low(setup, ball, det, 0);
      x = valid;
      measure_checks(setup, energy, x.data(), det, gauss_bad, gauss_min, uniform_bad, uniform_min);
      if (added == 0) break;
      continue;
    }
    valid = x, valid_min = std::min(gauss_min, uniform_min);
    const double e_after = energy.evaluate(x.data(), kBarrierEps, nullptr);
    if (activate_low(setup, ball, det, below) == 0 && e_before - e_after <= kEnergyTolerance * e_after) break;
  }
  for (const PatchPoints& P : points) r.active_points += static_cast<long>(P.active.size());
  r.work += energy.work();
  if (valid_min > r.min_det_before) {
    Multipatch improved = with_unknowns(fit, points, valid);
    SplineQuality q = spline_quality(improved, ball, reference_volume);
    r.min_scaled_after = std::min(q.gauss.min_scaled, q.uniform.min_scaled);
    if (r.min_scaled_after >= r.min_scaled_before) {
      fit = std::move(improved);
      quality = std::move(q);
      r.min_det_after = valid_min;
      r.improved = true;
    }
  }
  r.seconds = seconds();
  return r;
}

}  // namespace ballmap
