// SPDX-License-Identifier: GPL-3.0-or-later
// The isoparametric Poisson check: exact reproduction of spline solutions, optimal h-refinement
// rates on the seven-patch ball, C0 continuity of the multipatch space, the refinement
// prolongation, PCG against CHOLMOD, determinism, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>

#include <tbb/global_control.h>

#include "ballmap/fit/cubed_sphere.h"
#include "ballmap/fit/iga_poisson.h"
#include "ballmap/fit/multipatch_dofs.h"
#include "ballmap/fit/refinement_operator.h"

using namespace ballmap;

namespace {

// The identity map of [0,1]³ as a degree-p patch with n elements per direction (control points
// at the Greville abscissae: the geometry is linear).
Multipatch unit_cube(int p, int n) {
  std::array<BSplineBasis, 3> b{BSplineBasis::uniform(p, n), BSplineBasis::uniform(p, n), BSplineBasis::uniform(p, n)};
  const Eigen::VectorXd g = b[0].greville();
  const int m = static_cast<int>(g.size());
  TensorVolume V(b, Eigen::Matrix<double, Eigen::Dynamic, 3>(m * m * m, 3));
  for (int k = 0; k < m; ++k)
    for (int j = 0; j < m; ++j)
      for (int i = 0; i < m; ++i) V.control.row(V.index(i, j, k)) << g(i), g(j), g(k);
  return build_multipatch({V});
}

// u = x^p y^(p-1) z − 2 y^p z^(p-1) + x z^p + 1, of degree <= p in each variable.
ManufacturedSolution tensor_polynomial(int p) {
  ManufacturedSolution m;
  const auto pw = [](double t, int e) { return e < 0 ? 0.0 : std::pow(t, e); };
  const auto dd = [pw](double t, int e) { return e * pw(t, e - 1); };             // d/dt t^e
  const auto d2 = [pw](double t, int e) { return e * (e - 1) * pw(t, e - 2); };  // d²/dt² t^e
  m.u = [=](const Eigen::Vector3d& x) {
    return pw(x(0), p) * pw(x(1), p - 1) * x(2) - 2 * pw(x(1), p) * pw(x(2), p - 1) + x(0) * pw(x(2), p) + 1;
  };
  m.gradient = [=](const Eigen::Vector3d& x) {
    return Eigen::Vector3d(dd(x(0), p) * pw(x(1), p - 1) * x(2) + pw(x(2), p),
                           pw(x(0), p) * dd(x(1), p - 1) * x(2) - 2 * dd(x(1), p) * pw(x(2), p - 1),
                           pw(x(0), p) * pw(x(1), p - 1) - 2 * pw(x(1), p) * dd(x(2), p - 1) + x(0) * dd(x(2), p));
  };
  m.f = [=](const Eigen::Vector3d& x) {
    return -(d2(x(0), p) * pw(x(1), p - 1) * x(2) + pw(x(0), p) * d2(x(1), p - 1) * x(2) - 2 * d2(x(1), p) * pw(x(2), p - 1) -
             2 * pw(x(1), p) * d2(x(2), p - 1) + x(0) * d2(x(2), p));
  };
  return m;
}

}  // namespace

TEST(IgaPoisson, ReproducesASplineSolutionOnTheUnitCube) {
  for (int p : {2, 3}) {
    const Multipatch cube = unit_cube(p, 3);
    const ManufacturedSolution m = tensor_polynomial(p);
    const PoissonSolution s = solve_poisson(cube, m.f, m.u);
    EXPECT_EQ(s.dofs.count, (p + 3) * (p + 3) * (p + 3));
    EXPECT_EQ(s.boundary_dofs, s.dofs.count - (p + 1) * (p + 1) * (p + 1));
    const PoissonErrors e = poisson_errors(cube, s, m);
    EXPECT_LT(e.l2_rel(), 1e-10) << "p=" << p;
    EXPECT_LT(e.h1_rel(), 1e-10) << "p=" << p;
    EXPECT_GT(e.l2_norm, 0.5);
    // A function outside the space is not reproduced (the errors above measure something).
    const ManufacturedSolution sine = sine_solution();
    const PoissonSolution t = solve_poisson(cube, sine.f, sine.u);
    EXPECT_GT(poisson_errors(cube, t, sine).l2_rel(), 1e-4);
  }
}

TEST(IgaPoisson, OptimalRatesOnTheCubedSphereBall) {
  for (int p : {2, 3}) {
    const IgaCheck r = iga_check(cubed_sphere_ball(p, 2), 3);
    ASSERT_EQ(r.l2_errors.size(), 3u);
    ASSERT_EQ(r.l2_rates.size(), 2u);
    ASSERT_EQ(r.level_seconds.size(), 3u);
    EXPECT_EQ(r.elements, (std::vector<int>{7 * 8, 7 * 64, 7 * 512}));
    for (int k = 0; k < 3; ++k) {
      EXPECT_GT(r.l2_errors[k], 0);
      EXPECT_LT(r.l2_errors[k], 0.05);
      if (k > 0) {
        EXPECT_NEAR(r.l2_rates[k - 1], std::log2(r.l2_errors[k - 1] / r.l2_errors[k]), 1e-12);
      }
    }
    EXPECT_GE(r.l2_rates.back(), p + 1 - 0.15) << "p=" << p;
    EXPECT_GE(r.h1_rates.back(), p - 0.15) << "p=" << p;
    EXPECT_GT(r.seconds, 0);
  }
}

TEST(IgaPoisson, NumberingIdentifiesExactlyTheCoincidentControlPoints) {
  // On cubed_sphere_ball the interface control points are bit-identical and all others distinct,
  // so the global functions are the distinct control points.
  for (int p : {2, 3}) {
    const Multipatch mp = cubed_sphere_ball(p, 2);
    const MultipatchDofs dofs = number_dofs(mp);
    std::map<std::array<double, 3>, int> dof_of_point;
    for (size_t pi = 0; pi < mp.patches.size(); ++pi)
      for (int i = 0; i < mp.patches[pi].control.rows(); ++i) {
        const auto& c = mp.patches[pi].control;
        const auto [it, inserted] = dof_of_point.emplace(std::array<double, 3>{c(i, 0), c(i, 1), c(i, 2)}, dofs.global[pi][i]);
        EXPECT_EQ(it->second, dofs.global[pi][i]);
      }
    EXPECT_EQ(dofs.count, static_cast<int>(dof_of_point.size()));
    // The boundary functions are those of the six shells' back sides: 6 (n+p)² minus shared edges and corners.
    int boundary = 0;
    for (bool b : dofs.on_boundary) boundary += b;
    const int m = 2 + p;
    EXPECT_EQ(boundary, 6 * m * m - 12 * m + 8);
  }
}

TEST(IgaPoisson, SolutionIsContinuousAcrossInterfaces) {
  Multipatch mp = cubed_sphere_ball(3, 2);
  for (TensorVolume& V : mp.patches) V.refine_uniform();  // reversed-orientation sides no longer bit-identical
  const ManufacturedSolution m = sine_solution();
  const PoissonSolution s = solve_poisson(mp, m.f, m.u);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> unit(0, 1);
  ASSERT_EQ(mp.interfaces.size(), 18u);
  double jump = 0, scale = 0;
  for (const Interface& f : mp.interfaces) {
    const TensorVolume& A = mp.patches[f.first.patch];
    const int d = side_direction(f.first.side);
    for (int t = 0; t < 20; ++t) {
      Eigen::Vector3d uvw(unit(rng), unit(rng), unit(rng));
      uvw(d) = side_at_end(f.first.side) ? A.bases[d].hi() : A.bases[d].lo();
      const Eigen::Vector3d q = interface_partner_point(mp, f, uvw);
      ASSERT_LT((A.point(uvw) - mp.patches[f.second.patch].point(q)).norm(), 1e-13);
      const double ua = evaluate(mp, s, f.first.patch, uvw), ub = evaluate(mp, s, f.second.patch, q);
      jump = std::max(jump, std::abs(ua - ub));
      scale = std::max(scale, std::abs(ua));
    }
  }
  EXPECT_LT(jump, 1e-12);
  EXPECT_GT(scale, 0.1);
}

TEST(IgaPoisson, AssemblyDoesNotDependOnTheThreadCount) {
  const Multipatch mp = cubed_sphere_ball(2, 4);
  const ManufacturedSolution m = exp_sine_solution();
  const PoissonSolution parallel = solve_poisson(mp, m.f, m.u);
  PoissonSolution serial;
  {
    const tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    serial = solve_poisson(mp, m.f, m.u);
  }
  ASSERT_EQ(parallel.coefficients.size(), serial.coefficients.size());
  EXPECT_TRUE(parallel.coefficients == serial.coefficients);
}

TEST(IgaPoisson, RejectsBadInput) {
  const Multipatch mp = cubed_sphere_ball(2, 1);
  EXPECT_THROW(iga_check(mp, 0), std::invalid_argument);
  EXPECT_THROW(iga_check(mp, -1), std::invalid_argument);
  EXPECT_THROW(iga_check(Multipatch{}, 2), std::invalid_argument);
  const ManufacturedSolution m = sine_solution();
  Multipatch closed = mp;
  closed.boundary.clear();  // no Dirichlet side: the Neumann problem is singular
  EXPECT_THROW(solve_poisson(closed, m.f, m.u), std::invalid_argument);
  Multipatch uneven = mp;
  uneven.patches[0].refine_uniform();  // the inner cube no longer matches its shells
  EXPECT_THROW(number_dofs(uneven), std::invalid_argument);
  EXPECT_THROW(solve_poisson(uneven, m.f, m.u), std::invalid_argument);
}

TEST(IgaPoisson, ProlongationReproducesTheCoarseFunction) {
  for (int p : {2, 3}) {
    const Multipatch coarse = cubed_sphere_ball(p, 2);
    Multipatch fine = coarse;
    for (TensorVolume& V : fine.patches) V.refine_uniform();
    PoissonSolution c, f;  // only dofs and coefficients: functions of the coarse and the fine space
    c.dofs = number_dofs(coarse);
    f.dofs = number_dofs(fine);
    const Eigen::SparseMatrix<double, Eigen::RowMajor> P = multipatch_prolongation(coarse, c.dofs, fine, f.dofs);
    ASSERT_EQ(P.rows(), f.dofs.count);
    ASSERT_EQ(P.cols(), c.dofs.count);
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> unit(0, 1), coefficient(-1, 1);
    c.coefficients.resize(c.dofs.count);
    for (int g = 0; g < c.dofs.count; ++g) c.coefficients(g) = coefficient(rng);
    f.coefficients = P * c.coefficients;
    double diff = 0;
    for (size_t pi = 0; pi < coarse.patches.size(); ++pi)
      for (int t = 0; t < 50; ++t) {
        const Eigen::Vector3d uvw(unit(rng), unit(rng), unit(rng));
        diff = std::max(diff, std::abs(evaluate(coarse, c, static_cast<int>(pi), uvw) - evaluate(fine, f, static_cast<int>(pi), uvw)));
      }
    EXPECT_LT(diff, 1e-13) << "p=" << p;
    // A coarse function vanishing on the boundary has zero fine boundary coefficients.
    for (int g = 0; g < c.dofs.count; ++g)
      if (c.dofs.on_boundary[g]) c.coefficients(g) = 0;
    f.coefficients = P * c.coefficients;
    double boundary = 0;
    for (int g = 0; g < f.dofs.count; ++g)
      if (f.dofs.on_boundary[g]) boundary = std::max(boundary, std::abs(f.coefficients(g)));
    EXPECT_EQ(boundary, 0);
  }
  // Refining twice, or one direction only, is not one uniform refinement.
  const Multipatch coarse = cubed_sphere_ball(2, 1);
  Multipatch twice = coarse;
  for (TensorVolume& V : twice.patches) {
    V.refine_uniform();
    V.refine_uniform();
  }
  EXPECT_THROW(multipatch_prolongation(coarse, number_dofs(coarse), twice, number_dofs(twice)), std::invalid_argument);
  const Multipatch cube = unit_cube(2, 2);
  Multipatch one_direction = cube;
  one_direction.patches[0].refine_uniform(0);
  EXPECT_THROW(multipatch_prolongation(cube, number_dofs(cube), one_direction, number_dofs(one_direction)), std::invalid_argument);
}

TEST(IgaPoisson, UniformRefinementMatrixOfACubicBasis) {
  // Cubic dyadic subdivision: interior columns 1/8 (1, 4, 6, 4, 1); every row sums to one.
  const Eigen::MatrixXd R = Eigen::MatrixXd(uniform_refinement_matrix(BSplineBasis::uniform(3, 4)));
  ASSERT_EQ(R.rows(), 11);
  ASSERT_EQ(R.cols(), 7);
  const Eigen::VectorXd mask = (Eigen::VectorXd(5) << 1, 4, 6, 4, 1).finished() / 8;
  EXPECT_LT((R.col(3).segment(3, 5) - mask).norm(), 1e-15);
  EXPECT_LT((R.rowwise().sum() - Eigen::VectorXd::Ones(11)).norm(), 1e-14);
}

TEST(IgaPoisson, PcgAgreesWithCholmod) {
  // The same three levels by CHOLMOD everywhere and by PCG above level 0: two-grid at level 1, a
  // three-level V-cycle at level 2.
  const Multipatch ball = cubed_sphere_ball(3, 2);
  const ManufacturedSolution m = exp_sine_solution();
  PoissonSolverOptions iterative;
  iterative.direct_max_free = 0;
  PoissonHierarchy direct(m.f, m.u), pcg(m.f, m.u, iterative);
  Multipatch mp = ball;
  for (int k = 0; k < 3; ++k) {
    if (k > 0)
      for (TensorVolume& V : mp.patches) V.refine_uniform();
    const PoissonSolution a = direct.solve(mp), b = pcg.solve(mp);
    EXPECT_EQ(a.solver, "cholmod");
    EXPECT_EQ(a.cg_iterations, 0);
    EXPECT_LT(a.residual, 1e-12);
    EXPECT_EQ(b.solver, k == 0 ? "cholmod" : "pcg");
    if (k > 0) {
      EXPECT_GT(b.cg_iterations, 0);
      EXPECT_LT(b.cg_iterations, 80) << "level " << k;
      EXPECT_LE(b.residual, iterative.cg_tolerance);
    }
    ASSERT_EQ(a.coefficients.size(), b.coefficients.size());
    EXPECT_LT((a.coefficients - b.coefficients).lpNorm<Eigen::Infinity>(), 1e-9 * a.coefficients.lpNorm<Eigen::Infinity>())
        << "level " << k;
  }
  // A PCG level must be the previous geometry refined once.
  Multipatch unrelated = ball;
  for (TensorVolume& V : unrelated.patches) V.refine_uniform();
  EXPECT_THROW(pcg.solve(unrelated), std::invalid_argument);
}

TEST(IgaPoisson, OptimalRatesWithPcgOnTheCubedSphereBall) {
  PoissonSolverOptions iterative;
  iterative.direct_max_free = 0;
  const Multipatch ball = cubed_sphere_ball(3, 2);
  const IgaCheck r = iga_check(ball, 3, exp_sine_solution(), iterative);
  const IgaCheck d = iga_check(ball, 3, exp_sine_solution());
  EXPECT_EQ(r.solvers, (std::vector<std::string>{"cholmod", "pcg", "pcg"}));
  EXPECT_EQ(d.solvers, (std::vector<std::string>{"cholmod", "cholmod", "cholmod"}));
  ASSERT_EQ(r.cg_iterations.size(), 3u);
  EXPECT_EQ(r.cg_iterations[0], 0);
  EXPECT_GT(r.cg_iterations[2], 0);
  EXPECT_GE(r.l2_rates.back(), 4 - 0.15);
  EXPECT_GE(r.h1_rates.back(), 3 - 0.15);
  for (int k = 0; k < 2; ++k) {
    EXPECT_NEAR(r.l2_rates[k], d.l2_rates[k], 1e-6) << k;
    EXPECT_NEAR(r.h1_rates[k], d.h1_rates[k], 1e-6) << k;
  }
}

TEST(IgaPoisson, FourLevelsWithTheDefaultSolver) {
  // 2 -> 16 elements per patch direction: the last level (about 48k functions) is above the
  // CHOLMOD threshold and solved by PCG with the level-2 factorization as coarse solve.
  const IgaCheck r = iga_check(cubed_sphere_ball(3, 2), 4);
  EXPECT_EQ(r.solvers, (std::vector<std::string>{"cholmod", "cholmod", "cholmod", "pcg"}));
  EXPECT_GT(r.dofs[3], PoissonSolverOptions{}.direct_max_free);
  EXPECT_GT(r.cg_iterations[3], 0);
  ASSERT_EQ(r.l2_rates.size(), 3u);
  EXPECT_GE(r.l2_rates.back(), 4 - 0.15);
  EXPECT_GE(r.h1_rates.back(), 3 - 0.15);
}

TEST(IgaPoisson, PcgDoesNotDependOnTheThreadCount) {
  const Multipatch coarse = cubed_sphere_ball(2, 2);
  Multipatch fine = coarse;
  for (TensorVolume& V : fine.patches) V.refine_uniform();
  const ManufacturedSolution m = exp_sine_solution();
  PoissonSolverOptions iterative;
  iterative.direct_max_free = 0;
  const auto two_levels = [&] {
    PoissonHierarchy h(m.f, m.u, iterative);
    h.solve(coarse);
    return h.solve(fine);
  };
  const PoissonSolution parallel = two_levels();
  PoissonSolution serial;
  {
    const tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    serial = two_levels();
  }
  EXPECT_EQ(parallel.solver, "pcg");
  EXPECT_EQ(parallel.cg_iterations, serial.cg_iterations);
  EXPECT_TRUE(parallel.coefficients == serial.coefficients);
}
