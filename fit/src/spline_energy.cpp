// SPDX-License-Identifier: GPL-3.0-or-later
#include "spline_energy.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <ceres/gradient_problem.h>
#include <ceres/gradient_problem_solver.h>
#include <tbb/parallel_for.h>

#include <Eigen/LU>

#include "ballmap/core/foldover_free.h"
#include "ballmap/ceres/work_limit.h"
#include "ballmap/fit/gauss_legendre.h"
#include "ballmap/fit/jacobian_stats.h"

namespace ballmap::detail {

namespace {

constexpr int kMaxLbfgsIterations = 100;  // per solve: the check grids are evaluated after each

// Step sizes a line search may try (Ceres' default is 20). A solve's first step is -∇E, whose
// length goes with 1/L for a model of size L (E does not depend on the units) and grows with the
// barrier's steepness near a collapsing element, while the room to the barrier goes with L. Each
// failed trial shortens the step by a factor between 0.6 and 10⁻³, and after 20 the solve ended
// where it started (the surface pass on the bump scaled by 10⁻⁶ in test_surface_fit, and on a
// limbed model's steep spots).
constexpr int kLineSearchTrials = 60;

constexpr double kTheta = 0.8;

// A free boundary control point is tied to its fitted position by kAnchorWeight times the energy
// of an element's share of the ball per (its distance / h)², h the mean element's edge in the fit:
// moving it by h/10 costs about as much as an undistorted element.
constexpr double kAnchorWeight = 100;

// The share of the point-to-point distance in a SurfaceSample's term (the rest is point to plane).
constexpr double kPointToPoint = 0.1;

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

bool same_bases(const TensorVolume& a, const TensorVolume& b) {
  for (int d = 0; d < 3; ++d)
    if (a.bases[d].degree() != b.bases[d].degree() || a.bases[d].knots() != b.bases[d].knots()) return false;
  return true;
}

}  // namespace

template <class F>
void SplineEnergy::for_each_element(int p, int row_j, int row_k, const Eigen::MatrixX3d& controls, Eigen::MatrixX3d* grad,
                                    F&& f) const {
  const PatchPoints& P = points_[p];
  const TensorVolume& V = fit_.patches[p];
  const DirectionTable &tu = P.dirs[0], &tv = P.dirs[1], &tw = P.dirs[2];
  const int n = n_, m0 = static_cast<int>(tu.value.rows()), m1 = static_cast<int>(tv.value.rows());
  const int m2 = static_cast<int>(tw.value.rows());
  const int nu = static_cast<int>(tu.node.size()), nv = static_cast<int>(tv.node.size());
  using Vectors = std::vector<Eigen::Vector3d>;
  Vectors local(m0 * m1 * m2), S0(n * m1 * m2), S1(n * m1 * m2), T00(n * n * m2), T01(n * n * m2), T10(n * n * m2);
  std::vector<Eigen::Matrix3d> G(n * n * n);
  const int count0 = V.count(0);
  const int ej = row_j * n, ek = row_k * n;
  for (int ei = 0; ei < nu; ei += n) {
    if (!P.in_energy[ei / n + P.elements[0] * (row_j + P.elements[1] * row_k)]) continue;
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
          f(g, J_fit, Gq);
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
          grad->row(f0 + a + count0 * (b + m1 * c)) += sum.transpose();
        }
  }
}

template <class F>
void SplineEnergy::for_each_active_point(int p, int first, int last, const Eigen::MatrixX3d& controls, Eigen::MatrixX3d* grad,
                                         F&& f) const {
  const PatchPoints& P = points_[p];
  for (int i = first; i < last; ++i) {
    const ActivePoint& A = P.active[i];
    const std::vector<Eigen::Vector3d>& dN = A.gradient;
    const std::vector<int>& control = A.control;
    Eigen::Matrix3d J_fit = Eigen::Matrix3d::Zero();
    for (size_t q = 0; q < dN.size(); ++q) J_fit += controls.row(control[q]).transpose() * dN[q].transpose();
    Eigen::Matrix3d G = Eigen::Matrix3d::Zero();
    f(A, J_fit, G);
    if (grad)
      for (size_t q = 0; q < dN.size(); ++q) grad->row(control[q]) += (G * dN[q]).transpose();
  }
}

std::vector<SplineEnergy::Task> SplineEnergy::tasks() const {
  std::vector<Task> tasks;
  for (int p = 0; p < static_cast<int>(points_.size()); ++p) {
    const PatchPoints& P = points_[p];
    for (int k = 0; k < P.elements[2]; ++k)
      for (int j = 0; j < P.elements[1]; ++j) {
        const auto row = P.in_energy.begin() + P.elements[0] * (j + P.elements[1] * k);
        if (std::find(row, row + P.elements[0], 1) != row + P.elements[0]) tasks.push_back({p, Task::Kind::row, j, k});
      }
    const int active = static_cast<int>(P.active.size());
    for (int a = 0; a < active; a += kActiveChunk) tasks.push_back({p, Task::Kind::active, a, std::min(a + kActiveChunk, active)});
    if (surface_ && !(*surface_)[p].empty()) tasks.push_back({p, Task::Kind::surface, 0, 0});
  }
  return tasks;
}

double scaled_floor_term(const Eigen::Matrix3d& J, double floor, double w, Eigen::Matrix3d* dJ) {
  const double det = J.determinant();
  const Eigen::Vector3d norms = J.colwise().norm();
  if (!(det > 0) || !(norms.prod() > 0)) return 0;  // the barrier term is +∞ there
  const double s = det / norms.prod();
  if (s >= floor) return 0;
  const double r = floor / s - 1;
  if (dJ) {
    // ds/dJ = s (J⁻ᵀ - [c_i / |c_i|²]_i), c_i the columns.
    Eigen::Matrix3d ds = J.inverse().transpose();
    for (int i = 0; i < 3; ++i) ds.col(i) -= J.col(i) / (norms(i) * norms(i));
    *dJ += (-2 * w * r * floor / s) * ds;
  }
  return w * r * r;
}

double SplineEnergy::evaluate(const double* x, double eps, double* gradient) const {
  const int n = static_cast<int>(points_.size());
  std::vector<Eigen::MatrixX3d> C(n);
  for (int p = 0; p < n; ++p) C[p] = controls(p, x);
  const std::vector<Task> tasks = this->tasks();
  // Each task sums into its own energy, term count and gradient: an element row's gradient over
  // the control rows it touches (V.count(0) × (p+1)² rows, u fastest), the others' over the patch.
  std::vector<double> energy(tasks.size(), 0.0);
  std::vector<long> terms(tasks.size(), 0);
  std::vector<Eigen::MatrixX3d> grad(gradient ? tasks.size() : 0);
  tbb::parallel_for(size_t{0}, tasks.size(), [&](size_t t) {
    const Task& task = tasks[t];
    const int p = task.patch;
    const PatchPoints& P = points_[p];
    const TensorVolume& V = fit_.patches[p];
    Eigen::MatrixX3d* g = gradient ? &grad[t] : nullptr;
    // Adds w E(J) for J = J_fit · normalize, and the scaled-Jacobian floor's term of J_fit, and
    // sets dJ_fit = dE/dJ_fit.
    const auto term = [&](const Eigen::Matrix3d& J_fit, const Eigen::Matrix3d& normalize, double w, Eigen::Matrix3d& dJ_fit) {
      Eigen::Matrix3d dJ;
      energy[t] += foldover_free_energy(J_fit * normalize, kTheta, eps, w, gradient ? &dJ : nullptr);
      ++terms[t];
      if (gradient) dJ_fit = dJ * normalize.transpose();
      if (scaled_floor_ > 0) energy[t] += scaled_floor_term(J_fit, scaled_floor_, w, gradient ? &dJ_fit : nullptr);
    };
    switch (task.kind) {
      case Task::Kind::row:
        if (g) g->setZero(static_cast<Eigen::Index>(V.count(0)) * P.dirs[1].value.rows() * P.dirs[2].value.rows(), 3);
        for_each_element(p, task.a, task.b, C[p], g, [&](int q, const Eigen::Matrix3d& J_fit, Eigen::Matrix3d& dJ_fit) {
          term(J_fit, P.normalize[q], P.weight[q], dJ_fit);
        });
        break;
      case Task::Kind::active:
        if (g) g->setZero(V.control.rows(), 3);
        for_each_active_point(p, task.a, task.b, C[p], g,
                              [&](const ActivePoint& A, const Eigen::Matrix3d& J_fit, Eigen::Matrix3d& dJ_fit) {
                                term(J_fit, A.normalize, A.weight, dJ_fit);
                              });
        break;
      case Task::Kind::surface:
        if (g) g->setZero(V.control.rows(), 3);
        for (const SurfaceSample& S : (*surface_)[p]) {
          Eigen::Vector3d r = -S.target;
          for (size_t i = 0; i < S.control.size(); ++i) r += S.value[i] * C[p].row(S.control[i]).transpose();
          const double rn = S.normal.dot(r);
          energy[t] += S.weight * (rn * rn + kPointToPoint * r.squaredNorm());
          ++terms[t];
          if (g) {
            const Eigen::Vector3d d = 2 * S.weight * (rn * S.normal + kPointToPoint * r);
            for (size_t i = 0; i < S.control.size(); ++i) g->row(S.control[i]) += S.value[i] * d.transpose();
          }
        }
        break;
    }
  });
  double total = 0;
  for (size_t t = 0; t < tasks.size(); ++t) total += energy[t], work_ += terms[t];
  if (gradient) {
    // Each patch's tasks in order, then the patches in order.
    std::vector<Eigen::MatrixX3d> patch_grad(n);
    tbb::parallel_for(0, n, [&](int p) {
      const TensorVolume& V = fit_.patches[p];
      const PatchPoints& P = points_[p];
      patch_grad[p].setZero(V.control.rows(), 3);
      const int count0 = V.count(0), m1 = static_cast<int>(P.dirs[1].value.rows());
      const int m2 = static_cast<int>(P.dirs[2].value.rows());
      for (size_t t = 0; t < tasks.size(); ++t) {
        if (tasks[t].patch != p) continue;
        if (tasks[t].kind != Task::Kind::row) {
          patch_grad[p] += grad[t];
          continue;
        }
        const int f1 = P.dirs[1].first[tasks[t].a * n_], f2 = P.dirs[2].first[tasks[t].b * n_];
        for (int c = 0; c < m2; ++c)
          for (int b = 0; b < m1; ++b)
            for (int i = 0; i < count0; ++i)
              patch_grad[p].row(V.index(i, f1 + b, f2 + c)) += grad[t].row(i + count0 * (b + m1 * c));
      }
    });
    std::fill(gradient, gradient + num_parameters(), 0.0);
    for (int p = 0; p < n; ++p)
      for (int a = 0; a < patch_grad[p].rows(); ++a)
        if (points_[p].free[a] >= 0)
          for (int d = 0; d < 3; ++d) gradient[3 * points_[p].free[a] + d] += patch_grad[p](a, d);
  }
  for (int i = 0; i < num_parameters(); ++i)
    if (!std::isnan(anchor_[i])) {
      total += anchor_weight_ * (x[i] - anchor_[i]) * (x[i] - anchor_[i]);
      if (gradient) gradient[i] += 2 * anchor_weight_ * (x[i] - anchor_[i]);
    }
  return total;
}

std::pair<long, double> SplineEnergy::det_stats(const double* x) const {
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
    const PatchPoints& P = points_[p];
    for (int k = 0; k < P.elements[2]; ++k)
      for (int j = 0; j < P.elements[1]; ++j)
        for_each_element(p, j, k, C, nullptr,
                         [&](int q, const Eigen::Matrix3d& J_fit, Eigen::Matrix3d&) { count(J_fit * P.normalize[q]); });
    for_each_active_point(p, 0, static_cast<int>(P.active.size()), C, nullptr,
                          [&](const ActivePoint& A, const Eigen::Matrix3d& J_fit, Eigen::Matrix3d&) { count(J_fit * A.normalize); });
  }
  return {nonpositive, min_det};
}

void SplineEnergy::update_check_dets(const double* x, int grid, std::vector<std::vector<double>>& det) const {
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

SurfaceSample surface_sample(const TensorVolume& T, const Eigen::Vector3d& uvw) {
  std::array<int, 3> first{};
  std::array<Eigen::VectorXd, 3> value;
  for (int d = 0; d < 3; ++d) {
    const int span = T.bases[d].span(uvw(d));
    value[d] = T.bases[d].values(span, uvw(d));
    first[d] = span - T.bases[d].degree();
  }
  SurfaceSample s;
  for (int c = 0; c < value[2].size(); ++c)
    for (int b = 0; b < value[1].size(); ++b)
      for (int a = 0; a < value[0].size(); ++a)
        if (const double v = value[0](a) * value[1](b) * value[2](c); v != 0) {
          s.control.push_back(T.index(first[0] + a, first[1] + b, first[2] + c));
          s.value.push_back(v);
        }
  return s;
}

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

std::vector<double> grid_dets(const TensorVolume& V, const Eigen::MatrixX3d& C, const std::array<DirectionTable, 3>& t) {
  const TensorVolume W(V.bases, C);
  std::vector<double> det;
  det.reserve(t[0].node.size() * t[1].node.size() * t[2].node.size());
  W.for_each_grid_jacobian({t[0].node, t[1].node, t[2].node},
                           [&](int, int, int, const Eigen::Matrix3d& J) { det.push_back(J.determinant()); });
  return det;
}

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

int element_of(const PatchPoints& P, const CheckGrid& G, int q) {
  const int mu = static_cast<int>(G.dirs[0].node.size()), mv = static_cast<int>(G.dirs[1].node.size());
  return G.dirs[0].element[q % mu] +
         P.elements[0] * (G.dirs[1].element[(q / mu) % mv] + P.elements[1] * G.dirs[2].element[q / (mu * mv)]);
}

int lbfgs_solve(const SplineEnergy& energy, double eps, double* x, long work_limit) {
  const ceres::GradientProblem problem(new CeresSplineEnergy(energy, eps));
  WorkLimit<SplineEnergy> limit(energy, work_limit);
  ceres::GradientProblemSolver::Options o;
  o.line_search_direction_type = ceres::LBFGS;
  o.use_approximate_eigenvalue_bfgs_scaling = true;
  o.max_num_iterations = kMaxLbfgsIterations;
  o.max_num_line_search_step_size_iterations = kLineSearchTrials;
  o.callbacks.push_back(&limit);
  o.logging_type = ceres::SILENT;
  ceres::GradientProblemSolver::Summary summary;
  ceres::Solve(o, problem, x, &summary);
  return static_cast<int>(summary.iterations.size());
}


UntangleSetup untangle_setup(const Multipatch& fit, const Multipatch& ball, int n, int m,
                             const std::vector<PatchPoint>& extra) {
  const int n_patches = static_cast<int>(fit.patches.size());
  if (n_patches == 0 || ball.patches.size() != fit.patches.size())
    throw std::invalid_argument("untangle spline: the fit and the ball layout have different patch counts");
  for (int p = 0; p < n_patches; ++p)
    if (!same_bases(fit.patches[p], ball.patches[p]))
      throw std::invalid_argument("untangle spline: patch " + std::to_string(p) + " of the fit and the ball differ in bases");
  // The defaults of spline_quality: 3p/2 + 1 Gauss points per element, its det J interpolation nodes.
  const BSplineBasis& b0 = fit.patches[0].bases[0];
  if (n <= 0) n = (3 * b0.degree()) / 2 + 1;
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
      std::vector<double> nodes = jacobian_nodes(basis, m);
      for (const PatchPoint& e : extra)
        if (e.patch == p) nodes.push_back(std::clamp(e.uvw(d), basis.lo(), basis.hi()));
      std::sort(nodes.begin(), nodes.end());
      nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
      P.checks[1].dirs[d] = direction_table(basis, std::move(nodes), {});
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

std::vector<char> near_elements(const UntangleSetup& s, const Multipatch& work, const std::vector<std::vector<char>>& marked,
                                int rings) {
  std::vector<char> movable(s.dofs.count, 0);
  for (size_t p = 0; p < s.points.size(); ++p) {
    const PatchPoints& P = s.points[p];
    const TensorVolume& V = work.patches[p];
    const int ne0 = P.elements[0], ne1 = P.elements[1], ne2 = P.elements[2];
    for (int ek = 0; ek < ne2; ++ek)
      for (int ej = 0; ej < ne1; ++ej)
        for (int ei = 0; ei < ne0; ++ei) {
          if (!marked[p][ei + ne0 * (ej + ne1 * ek)]) continue;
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

std::vector<std::vector<char>> low_elements(const UntangleSetup& s, const std::array<std::vector<std::vector<double>>, 2>& det,
                                            double level) {
  std::vector<std::vector<char>> low(s.points.size());
  for (size_t p = 0; p < s.points.size(); ++p) {
    const PatchPoints& P = s.points[p];
    low[p].assign(static_cast<size_t>(P.elements[0]) * P.elements[1] * P.elements[2], 0);
    for (int grid = 0; grid < 2; ++grid)
      for (size_t q = 0; q < det[grid][p].size(); ++q)
        if (const double b = P.checks[grid].ball_det[q]; b > 0 && det[grid][p][q] * s.cube <= level * b)
          low[p][element_of(P, P.checks[grid], static_cast<int>(q))] = 1;
  }
  return low;
}

std::vector<char> near_low(const UntangleSetup& s, const Multipatch& work,
                           const std::array<std::vector<std::vector<double>>, 2>& det, int rings, double level) {
  return near_elements(s, work, low_elements(s, det, level), rings);
}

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
  ActivePoint A{grid, point, J_ball.inverse() * std::cbrt(s.cube), volume * J_ball.determinant(), {}, {}};
  node_gradients(ball.patches[p], G.dirs, ijk[0], ijk[1], ijk[2], A.gradient, A.control);
  s.points[p].active.push_back(std::move(A));
  G.is_active[point] = 1;
}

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

long activate_low(UntangleSetup& s, const Multipatch& ball, int grid, const std::vector<std::vector<double>>& det,
                  double level) {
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

long activate_low(UntangleSetup& s, const Multipatch& ball, const std::array<std::vector<std::vector<double>>, 2>& det,
                  double level) {
  return activate_low(s, ball, 0, det[0], level) + activate_low(s, ball, 1, det[1], level);
}

Multipatch with_unknowns(Multipatch net, const std::vector<PatchPoints>& points, const std::vector<double>& x) {
  for (size_t p = 0; p < points.size(); ++p)
    for (int a = 0; a < static_cast<int>(points[p].free.size()); ++a)
      if (points[p].free[a] >= 0)
        for (int d = 0; d < 3; ++d) net.patches[p].control(a, d) = x[3 * points[p].free[a] + d];
  return net;
}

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

void measure_checks(const UntangleSetup& s, const SplineEnergy& energy, const double* x,
                    std::array<std::vector<std::vector<double>>, 2>& det, long& gauss_bad, double& gauss_min,
                    long& node_bad, double& node_min) {
  for (int grid = 0; grid < 2; ++grid) energy.update_check_dets(x, grid, det[grid]);
  std::tie(gauss_bad, gauss_min) = check_stats(s, 0, det[0]);
  std::tie(node_bad, node_min) = check_stats(s, 1, det[1]);
}

long measure_all(UntangleSetup& s, const Multipatch& net, std::array<std::vector<std::vector<double>>, 2>& det,
                 long& gauss_bad, double& gauss_min, long& node_bad, double& node_min) {
  choose_unknowns(s, net, net, std::vector<char>(s.dofs.count, 1), false);
  const SplineEnergy all(net, s.points, s.unknowns, s.n, s.anchor, s.anchor_weight);
  measure_checks(s, all, s.x.data(), det, gauss_bad, gauss_min, node_bad, node_min);
  return all.work();
}

}  // namespace ballmap::detail
