// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/flipfix/untangle_solver.h"

#include <algorithm>
#include <cmath>

#include <ceres/gradient_problem.h>
#include <ceres/gradient_problem_solver.h>

#include "ball_region_manifold.h"
#include "ballmap/core/foldover_free.h"
#include "ballmap/ceres/work_limit.h"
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

ceres::GradientProblemSolver::Options lbfgs_options(const UntangleOptions& options,
                                                    WorkLimit<UntanglingEnergy>& limit) {
  ceres::GradientProblemSolver::Options o;
  o.line_search_direction_type = ceres::LBFGS;
  o.use_approximate_eigenvalue_bfgs_scaling = true;
  o.max_num_iterations = options.max_lbfgs_iterations;
  o.callbacks.push_back(&limit);
  o.logging_type = ceres::SILENT;
  return o;
}

// ε of the barrier phase: E_0 is +∞ (a failed evaluation) unless every det is positive.
constexpr double kBarrierEps = 0;

// ε of the first solve, as in Garanzha et al.'s 3D code: det J is relative to the target
// volume, so ε = 1 is the scale of a good tet. (Their 2D listing's ε = 0.2 |min(D_min, 0)| is
// tiny when the worst det is barely negative, e.g. a tet inscribed in the sphere, and then
// L-BFGS stalls on the stiff energy and leaves the tet inverted.)
constexpr double kInitialEps = 1;

// The faster schedule: the smaller of Garanzha et al.'s rule (garanzha_eps, D_min the smallest det
// over tets and triangles) and their 2D listing's
// ε = sqrt(10⁻¹² + 0.04 min(D_min, 0)²), which drops ε as soon as the worst det nears 0.
double fast_eps(double eps, double e_before, double e_after, double d_min) {
  const double d = std::min(d_min, 0.0);
  return std::min(garanzha_eps(eps, e_before, e_after, d_min), std::sqrt(1e-12 + 0.04 * d * d));
}

using EpsRule = double (*)(double eps, double e_before, double e_after, double d_min);

// Solves from x with ε = kInitialEps, then rule after each solve that left the region bad, then
// ε = 0 once it is good; at most max_outer solves, and ended once the work (from `work` on,
// which it adds to) reaches options.work_limit.
UntangleResult run_schedule(const RegionGeometry& region, std::vector<double>& x, const UntangleOptions& options,
                            EpsRule rule, int max_outer, long work) {
  UntangleResult result;
  result.eps = kInitialEps;
  result.work = work;
  std::vector<double> last_good;  // the latest good state: a barrier solve may end below a det floor
  for (; result.outer_iterations < max_outer && result.work < options.work_limit; ++result.outer_iterations) {
    const UntanglingEnergy energy(region, options.theta, result.eps);
    const double e_before = energy.evaluate(x.data(), nullptr);
    const ceres::GradientProblem problem(new CeresUntanglingEnergy(energy), new BallRegionManifold(region.on_sphere));
    ceres::GradientProblemSolver::Summary summary;
    WorkLimit<UntanglingEnergy> limit(energy, options.work_limit - result.work);
    ceres::Solve(lbfgs_options(options, limit), problem, x.data(), &summary);
    result.lbfgs_iterations += static_cast<int>(summary.iterations.size());
    project_on_sphere(region, x);
    const double e_after = energy.evaluate(x.data(), nullptr);
    const UntanglingEnergy::MinDet m = energy.min_det(x.data());
    result.work += energy.work();
    result.min_tet_det = m.tet;
    result.min_face_det = m.face;
    const bool barrier_solve = result.eps <= kBarrierEps;
    result.good = m.margin > 0 && m.face > 0 && interior_in_ball(region, x);
    if (result.good) last_good = x;
    if (result.good && barrier_solve && e_before - e_after <= options.energy_tolerance * e_after) {
      ++result.outer_iterations;
      break;
    }
    result.eps = result.good ? kBarrierEps : rule(result.eps, e_before, e_after, std::min(m.tet, m.face));
  }
  if (!result.good && !last_good.empty()) {
    x = std::move(last_good);
    const UntanglingEnergy::MinDet m = UntanglingEnergy(region, options.theta, 0).min_det(x.data());
    result = {true, result.outer_iterations, result.lbfgs_iterations, m.tet, m.face, kBarrierEps, result.work};
  }
  return result;
}

}  // namespace

UntangleResult untangle(const RegionGeometry& region, std::vector<double>& x, const UntangleOptions& options) {
  project_on_sphere(region, x);
  const std::vector<double> initial = x;
  const UntangleResult fast = run_schedule(region, x, options, fast_eps, options.fast_outer_iterations, 0);
  if (fast.good) return fast;
  x = initial;
  UntangleResult result = run_schedule(region, x, options, garanzha_eps, options.max_outer_iterations, fast.work);
  result.outer_iterations += fast.outer_iterations;
  result.lbfgs_iterations += fast.lbfgs_iterations;
  return result;
}

}  // namespace ballmap
