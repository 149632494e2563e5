// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/flipfix/untangle_solver.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <ceres/gradient_problem.h>
#include <ceres/gradient_problem_solver.h>

#include "ball_region_manifold.h"
#include "ballmap/flipfix/untangling_energy.h"

namespace ballmap {

namespace {

// E_ε as a Ceres first-order function; a non-finite value is reported as a failed evaluation,
// which makes the line search step back.
class CeresUntanglingEnergy final : public ceres::FirstOrderFunction {
 public:
  explicit CeresUntanglingEnergy(const UntanglingEnergy& energy) : energy_(energy) {}
  bool Evaluate(const double* x, double* cost, double* gradient) const override {
    *cost = energy_.evaluate(x, gradient);
    return std::isfinite(*cost);
  }
  int NumParameters() const override { return energy_.num_parameters(); }

 private:
  const UntanglingEnergy& energy_;
};

void project_on_sphere(const RegionGeometry& region, std::vector<double>& x) {
  for (int i = 0; i < region.num_free; ++i)
    if (region.on_sphere[i]) Eigen::Map<Eigen::Vector3d>(x.data() + 3 * i).normalize();
}

bool interior_in_ball(const RegionGeometry& region, const std::vector<double>& x) {
  for (int i = 0; i < region.num_free; ++i)
    if (!region.on_sphere[i] && Eigen::Map<const Eigen::Vector3d>(x.data() + 3 * i).squaredNorm() > 1) return false;
  return true;
}

ceres::GradientProblemSolver::Options lbfgs_options(const UntangleOptions& options, double seconds_left) {
  ceres::GradientProblemSolver::Options o;
  o.line_search_direction_type = ceres::LBFGS;
  o.use_approximate_eigenvalue_bfgs_scaling = true;
  o.max_num_iterations = options.max_lbfgs_iterations;
  o.max_solver_time_in_seconds = seconds_left;
  o.logging_type = ceres::SILENT;
  return o;
}

// ε of the barrier phase: E_0 is +∞ (a failed evaluation) unless every det is positive.
constexpr double kBarrierEps = 0;

// The regularization of Garanzha et al.'s listing: ε = sqrt(10⁻¹² + 0.04 min(D_min, 0)²).
double regularization(const UntanglingEnergy::MinDet& m) {
  const double d = std::min(std::min(m.tet, m.face), 0.0);
  return std::sqrt(1e-12 + 0.04 * d * d);
}

}  // namespace

UntangleResult untangle(const RegionGeometry& region, std::vector<double>& x, const UntangleOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  auto seconds_left = [&] {
    return options.time_limit_seconds - std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  project_on_sphere(region, x);
  UntangleResult result;
  result.eps = regularization(UntanglingEnergy(region, options.theta, 1).min_det(x.data()));
  std::vector<double> last_good;  // the latest good state: a barrier solve may end below delta
  for (; result.outer_iterations < options.max_outer_iterations && seconds_left() > 0; ++result.outer_iterations) {
    const UntanglingEnergy energy(region, options.theta, result.eps);
    const double e_before = energy.evaluate(x.data(), nullptr);
    const ceres::GradientProblem problem(new CeresUntanglingEnergy(energy), new BallRegionManifold(region.on_sphere));
    ceres::GradientProblemSolver::Summary summary;
    ceres::Solve(lbfgs_options(options, seconds_left()), problem, x.data(), &summary);
    result.lbfgs_iterations += static_cast<int>(summary.iterations.size());
    project_on_sphere(region, x);
    const double e_after = energy.evaluate(x.data(), nullptr);
    const UntanglingEnergy::MinDet m = energy.min_det(x.data());
    result.min_tet_det = m.tet;
    result.min_face_det = m.face;
    const bool barrier_solve = result.eps <= kBarrierEps;
    result.good = m.tet > options.delta && m.face > 0 && interior_in_ball(region, x);
    if (result.good) last_good = x;
    if (result.good && barrier_solve && e_before - e_after <= options.energy_tolerance * e_after) {
      ++result.outer_iterations;
      break;
    }
    result.eps = result.good ? kBarrierEps : regularization(m);
  }
  if (!result.good && !last_good.empty()) {
    x = std::move(last_good);
    const UntanglingEnergy::MinDet m = UntanglingEnergy(region, options.theta, 0).min_det(x.data());
    result = {true, result.outer_iterations, result.lbfgs_iterations, m.tet, m.face, kBarrierEps};
  }
  return result;
}

}  // namespace ballmap
