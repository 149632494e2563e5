// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/fit/spline_untangle.h"

#include <algorithm>
#include <chrono>
#include <cmath>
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
#include "ballmap/fit/gauss_legendre.h"
#include "ballmap/fit/multipatch_dofs.h"

namespace ballmap {

namespace {

constexpr double kTheta = 0.8;
// As flipfix's untangle: D is relative to the mean volume ratio, so ε = 1 is the scale of a good point.
constexpr double kInitialEps = 1;
constexpr double kBarrierEps = 0;  // E_0 is +∞ (a failed evaluation) unless every D > 0
constexpr int kMaxOuterIterations = 100;
constexpr int kMaxLbfgsIterations = 300;
constexpr double kEnergyTolerance = 1e-3;

// The Gauss nodes of one direction of a patch (all elements, ascending) and the basis functions
// nonzero there.
struct DirectionTable {
  std::vector<double> node, weight;  // nodes
  std::vector<int> first;            // nodes: index of the first nonzero function (span - p)
  Eigen::MatrixXd value, slope;      // p+1 by nodes: N and N' of functions first .. first + p
};

DirectionTable direction_table(const BSplineBasis& basis, int n) {
  DirectionTable t;
  const std::vector<double> b = basis.breakpoints();
  for (size_t e = 0; e + 1 < b.size(); ++e) {
    Eigen::VectorXd x, w;
    gauss_legendre(n, b[e], b[e + 1], x, w);
    t.node.insert(t.node.end(), x.begin(), x.end());
    t.weight.insert(t.weight.end(), w.begin(), w.end());
  }
  const int p = basis.degree(), m = static_cast<int>(t.node.size());
  t.first.resize(m);
  t.value.resize(p + 1, m);
  t.slope.resize(p + 1, m);
  for (int q = 0; q < m; ++q) {
    const int span = basis.span(t.node[q]);
    const Eigen::MatrixXd D = basis.derivatives(span, t.node[q], 1);
    t.first[q] = span - p;
    t.value.col(q) = D.row(0).transpose();
    t.slope.col(q) = D.row(1).transpose();
  }
  return t;
}

// One patch's Gauss points, u fastest (for_each_gauss_point order), and its unknowns.
struct PatchPoints {
  std::array<DirectionTable, 3> dirs;
  std::vector<Eigen::Matrix3d> normalize;  // points: J_ball⁻¹ c, so J = J_fit · normalize
  std::vector<double> weight;              // points: w_g det J_ball
  std::vector<int> free;                   // control index -> unknown (free dof) or -1 (fixed)
};

// E_ε of untangle_spline over the unknowns x (3 per free dof); the fixed control points are read
// from the patches.
class SplineEnergy {
 public:
  SplineEnergy(const Multipatch& fit, const std::vector<PatchPoints>& points, int unknowns, int n)
      : fit_(fit), points_(points), unknowns_(unknowns), n_(n) {}

  int num_parameters() const { return 3 * unknowns_; }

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

  // E_ε(x); with gradient non-null also dE/dx (overwritten). Patches run in parallel, each into
  // its own buffer, summed in patch order: the result does not depend on the scheduling.
  double evaluate(const double* x, double eps, double* gradient) const {
    const int n = static_cast<int>(points_.size());
    std::vector<double> energy(n, 0.0);
    std::vector<Eigen::MatrixX3d> grad(gradient ? n : 0);
    tbb::parallel_for(0, n, [&](int p) {
      const PatchPoints& P = points_[p];
      if (gradient) grad[p].setZero(fit_.patches[p].control.rows(), 3);
      for_each_element(p, controls(p, x), gradient ? &grad[p] : nullptr,
                       [&](int g, const Eigen::Matrix3d& J, Eigen::Matrix3d& dJ_fit) {
                         Eigen::Matrix3d dJ;
                         energy[p] += foldover_free_energy(J, kTheta, eps, P.weight[g], gradient ? &dJ : nullptr);
                         if (gradient) dJ_fit = dJ * P.normalize[g].transpose();  // J = J_fit · normalize
                       });
    });
    double total = 0;
    for (int p = 0; p < n; ++p) total += energy[p];
    if (gradient) {
      std::fill(gradient, gradient + num_parameters(), 0.0);
      for (int p = 0; p < n; ++p)
        for (int a = 0; a < grad[p].rows(); ++a)
          if (points_[p].free[a] >= 0)
            for (int d = 0; d < 3; ++d) gradient[3 * points_[p].free[a] + d] += grad[p](a, d);
    }
    return total;
  }

  // The number of Gauss points with D <= 0 and the smallest D.
  std::pair<long, double> det_stats(const double* x) const {
    long nonpositive = 0;
    double min_det = std::numeric_limits<double>::infinity();
    for (int p = 0; p < static_cast<int>(points_.size()); ++p)
      for_each_element(p, controls(p, x), nullptr, [&](int, const Eigen::Matrix3d& J, Eigen::Matrix3d&) {
        const double D = J.determinant();
        min_det = std::min(min_det, D);
        if (D <= 0) ++nonpositive;
      });
    return {nonpositive, min_det};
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

bool same_bases(const TensorVolume& a, const TensorVolume& b) {
  for (int d = 0; d < 3; ++d)
    if (a.bases[d].degree() != b.bases[d].degree() || a.bases[d].knots() != b.bases[d].knots()) return false;
  return true;
}

// The Gauss points of fit (n per element direction) with their normalized ball Jacobians, and the
// unknowns: the interior global dofs in global order; x (3 unknowns) from their first copies.
struct UntangleSetup {
  std::vector<PatchPoints> points;
  int n = 0;  // Gauss points per element direction
  int unknowns = 0;
  std::vector<double> x;
};

UntangleSetup untangle_setup(const Multipatch& fit, const Multipatch& ball, int n) {
  const int n_patches = static_cast<int>(fit.patches.size());
  if (n_patches == 0 || ball.patches.size() != fit.patches.size())
    throw std::invalid_argument("untangle spline: the fit and the ball layout have different patch counts");
  for (int p = 0; p < n_patches; ++p)
    if (!same_bases(fit.patches[p], ball.patches[p]))
      throw std::invalid_argument("untangle spline: patch " + std::to_string(p) + " of the fit and the ball differ in bases");
  if (n <= 0)
    for (const BSplineBasis& b : fit.patches[0].bases) n = std::max(n, b.degree() + 1);
  UntangleSetup s;
  s.n = n;
  const MultipatchDofs dofs = number_dofs(fit);
  std::vector<int> unknown(dofs.count, -1);  // global dof -> unknown
  for (int g = 0; g < dofs.count; ++g)
    if (!dofs.on_boundary[g]) unknown[g] = s.unknowns++;
  s.points.resize(n_patches);
  double volume_ball = 0, volume_fit = 0;
  for (int p = 0; p < n_patches; ++p) {
    PatchPoints& P = s.points[p];
    for (int d = 0; d < 3; ++d) P.dirs[d] = direction_table(fit.patches[p].bases[d], n);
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
    P.free.resize(fit.patches[p].control.rows());
    for (int a = 0; a < static_cast<int>(P.free.size()); ++a) P.free[a] = unknown[dofs.global[p][a]];
  }
  if (!(volume_fit > 0)) throw std::invalid_argument("untangle spline: the fit has no positive volume");
  const double c = std::cbrt(volume_ball / volume_fit);
  for (PatchPoints& P : s.points)
    for (Eigen::Matrix3d& A : P.normalize) A *= c;
  s.x.resize(3 * s.unknowns);
  for (int p = n_patches - 1; p >= 0; --p)  // backwards: the first copy is written last
    for (int a = 0; a < static_cast<int>(s.points[p].free.size()); ++a)
      if (s.points[p].free[a] >= 0)
        for (int d = 0; d < 3; ++d) s.x[3 * s.points[p].free[a] + d] = fit.patches[p].control(a, d);
  return s;
}

}  // namespace

double spline_untangle_energy(const Multipatch& fit, const Multipatch& ball, double eps, int gauss_points_per_direction,
                              Eigen::VectorXd* gradient) {
  const UntangleSetup s = untangle_setup(fit, ball, gauss_points_per_direction);
  const SplineEnergy energy(fit, s.points, s.unknowns, s.n);
  if (gradient) gradient->resize(energy.num_parameters());
  return energy.evaluate(s.x.data(), eps, gradient ? gradient->data() : nullptr);
}

SplineUntangleResult untangle_spline(Multipatch& fit, const Multipatch& ball, int gauss_points_per_direction,
                                     double time_limit_seconds) {
  const auto start = std::chrono::steady_clock::now();
  const auto seconds = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  UntangleSetup setup = untangle_setup(fit, ball, gauss_points_per_direction);
  const std::vector<PatchPoints>& points = setup.points;
  const int unknowns = setup.unknowns, n_patches = static_cast<int>(points.size());
  std::vector<double>& x = setup.x;
  const SplineEnergy energy(fit, points, unknowns, setup.n);
  SplineUntangleResult r;
  r.free_control_points = unknowns;
  for (const PatchPoints& P : points) r.points += static_cast<long>(P.weight.size());
  std::tie(r.nonpositive_before, r.min_det_before) = energy.det_stats(x.data());
  r.nonpositive_after = r.nonpositive_before;
  r.min_det_after = r.min_det_before;
  if (r.nonpositive_before == 0 || unknowns == 0) {
    r.success = r.nonpositive_before == 0;
    r.seconds = seconds();
    return r;
  }

  // ε continuation (as flipfix's run_schedule with Garanzha et al.'s rule).
  double eps = kInitialEps;
  std::vector<double> last_good;
  for (; r.outer_iterations < kMaxOuterIterations && seconds() < time_limit_seconds; ++r.outer_iterations) {
    const double e_before = energy.evaluate(x.data(), eps, nullptr);
    const ceres::GradientProblem problem(new CeresSplineEnergy(energy, eps));
    ceres::GradientProblemSolver::Options o;
    o.line_search_direction_type = ceres::LBFGS;
    o.use_approximate_eigenvalue_bfgs_scaling = true;
    o.max_num_iterations = kMaxLbfgsIterations;
    o.max_solver_time_in_seconds = time_limit_seconds - seconds();
    o.logging_type = ceres::SILENT;
    ceres::GradientProblemSolver::Summary summary;
    ceres::Solve(o, problem, x.data(), &summary);
    r.lbfgs_iterations += static_cast<int>(summary.iterations.size());
    const double e_after = energy.evaluate(x.data(), eps, nullptr);
    std::tie(r.nonpositive_after, r.min_det_after) = energy.det_stats(x.data());
    const bool good = r.nonpositive_after == 0, barrier = eps <= kBarrierEps;
    if (good) last_good = x;
    if (good && barrier && e_before - e_after <= kEnergyTolerance * e_after) {
      ++r.outer_iterations;
      break;
    }
    eps = good ? kBarrierEps : garanzha_eps(eps, e_before, e_after, r.min_det_after);
  }
  if (!last_good.empty() && r.nonpositive_after > 0) {
    x = std::move(last_good);
    std::tie(r.nonpositive_after, r.min_det_after) = energy.det_stats(x.data());
  }
  r.success = r.nonpositive_after == 0;
  if (r.nonpositive_after < r.nonpositive_before)
    for (int p = 0; p < n_patches; ++p)
      for (int a = 0; a < static_cast<int>(points[p].free.size()); ++a)
        if (points[p].free[a] >= 0)
          for (int d = 0; d < 3; ++d) fit.patches[p].control(a, d) = x[3 * points[p].free[a] + d];
  r.seconds = seconds();
  return r;
}

}  // namespace ballmap
