// SPDX-License-Identifier: GPL-3.0-or-later
#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "ballmap/fit/element_quadrature.h"
#include "ballmap/fit/iga_poisson.h"

namespace ballmap {

ManufacturedSolution sine_solution() {
  constexpr double pi = std::numbers::pi;
  ManufacturedSolution m;
  m.u = [](const Eigen::Vector3d& x) { return std::sin(pi * x(0)) * std::sin(pi * x(1)) * std::sin(pi * x(2)); };
  m.gradient = [](const Eigen::Vector3d& x) {
    const double s0 = std::sin(pi * x(0)), s1 = std::sin(pi * x(1)), s2 = std::sin(pi * x(2));
    return Eigen::Vector3d(pi * std::cos(pi * x(0)) * s1 * s2, pi * s0 * std::cos(pi * x(1)) * s2,
                           pi * s0 * s1 * std::cos(pi * x(2)));
  };
  m.f = [u = m.u](const Eigen::Vector3d& x) { return 3 * pi * pi * u(x); };
  return m;
}

ManufacturedSolution exp_sine_solution() {
  ManufacturedSolution m;
  m.u = [](const Eigen::Vector3d& x) { return std::exp(x(0)) * std::sin(x(1) + x(2)); };
  m.gradient = [](const Eigen::Vector3d& x) {
    const double e = std::exp(x(0)), c = std::cos(x(1) + x(2));
    return Eigen::Vector3d(e * std::sin(x(1) + x(2)), e * c, e * c);
  };
  m.f = m.u;
  return m;
}

ManufacturedSolution rescaled(const ManufacturedSolution& m, const Eigen::Vector3d& center, double scale) {
  ManufacturedSolution r;
  r.u = [m, center, scale](const Eigen::Vector3d& x) { return m.u((x - center) / scale); };
  r.gradient = [m, center, scale](const Eigen::Vector3d& x) -> Eigen::Vector3d { return m.gradient((x - center) / scale) / scale; };
  r.f = [m, center, scale](const Eigen::Vector3d& x) { return m.f((x - center) / scale) / (scale * scale); };
  return r;
}

PoissonErrors poisson_errors(const Multipatch& mp, const PoissonSolution& s, const ManufacturedSolution& exact) {
  // Per element [l2², h1², ‖u‖², |u|₁²], computed in parallel and summed in (patch, element) order.
  std::vector<VolumeQuadrature> rules;
  std::vector<size_t> first{0};  // first[pi]: the index of patch pi's first element
  for (const TensorVolume& V : mp.patches) {
    const int n = std::max({V.bases[0].degree(), V.bases[1].degree(), V.bases[2].degree()}) + 2;
    rules.emplace_back(V, std::array<int, 3>{n, n, n});
    first.push_back(first.back() + rules.back().element_count());
  }
  std::vector<Eigen::Vector4d> sums(first.back());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, sums.size()), [&](const tbb::blocked_range<size_t>& range) {
    ElementGeometry g;
    Eigen::VectorXd c, uh;  // the element's coefficients; u_h at the nodes
    Eigen::Matrix3Xd duh;   // ∇u_h at the nodes
    for (size_t i = range.begin(); i < range.end(); ++i) {
      const size_t pi = std::upper_bound(first.begin(), first.end(), i) - first.begin() - 1;
      const VolumeQuadrature& Q = rules[pi];
      const std::array<int, 3> el = Q.element(static_cast<int>(i - first[pi]));
      element_geometry(mp.patches[pi], Q, el, g);
      c.resize(g.local.size());
      for (size_t a = 0; a < g.local.size(); ++a) c(a) = s.coefficients(s.dofs.global[pi][g.local[a]]);
      element_field(Q, el, g, c, uh, duh);
      Eigen::Vector4d t = Eigen::Vector4d::Zero();
      for (int q = 0; q < g.dx.size(); ++q) {
        const Eigen::Vector3d x = g.points.col(q);
        const double u = exact.u(x);
        const Eigen::Vector3d du = exact.gradient(x);
        const double e = u - uh(q);
        const Eigen::Vector3d de = du - duh.col(q);
        t += g.dx(q) * Eigen::Vector4d(e * e, de.squaredNorm(), u * u, du.squaredNorm());
      }
      sums[i] = t;
    }
  });
  Eigen::Vector4d t = Eigen::Vector4d::Zero();
  for (const Eigen::Vector4d& v : sums) t += v;
  return {std::sqrt(t(0)), std::sqrt(t(1)), std::sqrt(t(2)), std::sqrt(t(3))};
}

IgaCheck iga_check(const Multipatch& geometry, int levels) {
  if (geometry.patches.empty()) throw std::invalid_argument("iga-check: no patch");
  Eigen::Vector3d lo = geometry.patches[0].control.colwise().minCoeff(), hi = geometry.patches[0].control.colwise().maxCoeff();
  for (const TensorVolume& V : geometry.patches) {
    lo = lo.cwiseMin(V.control.colwise().minCoeff().transpose());
    hi = hi.cwiseMax(V.control.colwise().maxCoeff().transpose());
  }
  return iga_check(geometry, levels, rescaled(exp_sine_solution(), (lo + hi) / 2, (hi - lo).maxCoeff() / 2));
}

IgaCheck iga_check(const Multipatch& geometry, int levels, const ManufacturedSolution& exact, const PoissonSolverOptions& options) {
  if (levels < 1) throw std::invalid_argument("iga-check: " + std::to_string(levels) + " refinement levels (need >= 1)");
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  IgaCheck r;
  Multipatch mp = geometry;
  PoissonHierarchy solver(exact.f, exact.u, options);
  for (int k = 0; k < levels; ++k) {
    const auto level_start = Clock::now();
    if (k > 0)
      for (TensorVolume& V : mp.patches) V.refine_uniform();
    const PoissonSolution s = solver.solve(mp);
    const PoissonErrors e = poisson_errors(mp, s, exact);
    r.elements.push_back(element_count(mp));
    r.dofs.push_back(s.dofs.count);
    r.l2_errors.push_back(e.l2_rel());
    r.h1_errors.push_back(e.h1_rel());
    r.solvers.push_back(s.solver);
    r.cg_iterations.push_back(s.cg_iterations);
    if (k > 0) {
      r.l2_rates.push_back(std::log2(r.l2_errors[k - 1] / r.l2_errors[k]));
      r.h1_rates.push_back(std::log2(r.h1_errors[k - 1] / r.h1_errors[k]));
    }
    r.level_seconds.push_back(std::chrono::duration<double>(Clock::now() - level_start).count());
  }
  r.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return r;
}

double iga_finest_functions(const Multipatch& geometry, int levels) {
  double functions = 0;
  for (const TensorVolume& V : geometry.patches) {
    double n = 1;
    for (const BSplineBasis& b : V.bases)
      n *= std::ldexp(static_cast<double>(b.breakpoints().size() - 1), levels - 1) + b.degree();
    functions += n;
  }
  return functions;
}

}  // namespace ballmap
