// SPDX-License-Identifier: GPL-3.0-or-later
// MFEM itself reads the MFEM NURBS files of write_mfem_nurbs as the splines they were written from:
// the same points at the same parameters, det J > 0 after 0, 1 and 2 uniform refinements in MFEM,
// and a Poisson solve in MFEM's isogeometric space that converges at about the rate p + 1. Cases: seven
// patches with uniform and with non-symmetric knot lines on every axis (also with a shell whose
// directions run against the knot vectors it shares), and one patch; degrees 2 and 3.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include <gtest/gtest.h>
#include <mfem.hpp>

#include "ballmap/core/error.h"
#include "ballmap/fit/cubed_sphere.h"
#include "ballmap/io/mfem_nurbs.h"
#include "../mfem_test_splines.h"
#include "mfem_oracle.h"

using namespace ballmap;
using namespace ballmap::testing_splines;

namespace {

// One patch with knots at 0.2, 0.7 and 0.4 inserted along u, v and w.
Multipatch skewed_single(int degree) {
  Multipatch mp = single_patch_ball(degree, 3);
  mp.patches[0].insert_knot(0, 0.2);
  mp.patches[0].insert_knot(1, 0.7);
  mp.patches[0].insert_knot(2, 0.4);
  return build_multipatch(mp.patches);
}

struct Case {
  std::string name;
  int degree;
  Multipatch (*make)(int degree);
  // det J at level 0 also on a 7³ grid of points per element, faces included: not for one patch,
  // whose det J vanishes on the cube's edges (single_patch_ball).
  int grid = 7;
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

Multipatch seven_uniform(int degree) { return cubed_sphere_ball(degree, 3); }
Multipatch seven_skewed(int degree) { return cubed_sphere_ball(degree, skewed_knots()); }

class MfemOracle : public testing::TestWithParam<Case> {};

TEST_P(MfemOracle, ReadsOurSplineRefinesAndSolves) {
  const Case& c = GetParam();
  const Multipatch mp = c.make(c.degree);
  const std::string path = (std::filesystem::temp_directory_path() / ("ballmap_mfem_oracle_" + c.name + ".mesh")).string();
  write_mfem_nurbs(path, mp);

  mfem::Mesh mesh = mfem_oracle::load(path);
  EXPECT_EQ(mesh.GetNE(), element_count(mp));
  const mfem_oracle::GeometryComparison g = mfem_oracle::compare_geometry(mesh, mp, 5);
  for (long n : g.points_per_patch) EXPECT_GE(n, 1000);
  EXPECT_LE(g.max_distance, 1e-10 * g.diagonal) << "max distance " << g.max_distance << ", diagonal " << g.diagonal;
  std::cout << c.name << ": max distance / diagonal " << g.max_distance / g.diagonal << "\n";

  std::vector<double> errors;
  for (int level = 0; level <= 2; ++level) {
    if (level > 0) mesh.UniformRefinement();
    const mfem_oracle::JacobianRange J = mfem_oracle::jacobian_range(mesh, level == 0 ? c.grid : 0);
    EXPECT_GT(J.min_det, 0) << "level " << level;
    const mfem_oracle::PoissonResult P = mfem_oracle::solve_poisson(mesh);
    EXPECT_TRUE(P.converged) << "level " << level;
    errors.push_back(P.l2_error);
    std::cout << c.name << " level " << level << ": " << J.elements << " elements, min det J " << J.min_det
              << ", min scaled J " << J.min_scaled << "; Poisson " << P.dofs << " dofs, " << P.iterations
              << " CG iterations, L2 error " << P.l2_error << " (relative " << P.l2_relative << ")"
              << (level > 0 ? ", rate " + std::to_string(std::log2(errors[level - 1] / errors[level])) : "") << "\n";
  }
  // The L2 rate p + 1, within 0.6: three and six spans of the skewed knot lines are not yet asymptotic.
  EXPECT_GE(std::log2(errors[1] / errors[2]), c.degree + 1 - 0.6);
  std::filesystem::remove(path);
}

// The fault of issue 20, shown by MFEM: the same file with two vertex numbers exchanged (so that
// edges are listed from the higher vertex) is read by MFEM as another spline, and read_mfem_nurbs,
// which follows MFEM's reading, refuses it.
TEST(MfemOracleRenumbered, MfemReadsAnotherSplineAndOurReaderRefusesIt) {
  const Multipatch mp = seven_skewed(2);
  const std::string path = (std::filesystem::temp_directory_path() / "ballmap_mfem_oracle_renumbered.mesh").string();
  write_mfem_nurbs(path, mp);
  std::ifstream in(path);
  const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  std::ofstream(path) << swap_vertex_labels(text, 0, 1);
  mfem::Mesh mesh = mfem_oracle::load(path);
  const mfem_oracle::GeometryComparison g = mfem_oracle::compare_geometry(mesh, mp, 5);
  std::cout << "renumbered: max distance / diagonal " << g.max_distance / g.diagonal << "\n";
  EXPECT_GT(g.max_distance, 1e-3 * g.diagonal);
  EXPECT_THROW(read_mfem_nurbs(path), InputError);
  std::filesystem::remove(path);
}

INSTANTIATE_TEST_SUITE_P(Cases, MfemOracle,
                         testing::Values(Case{"seven_uniform_p2", 2, seven_uniform}, Case{"seven_uniform_p3", 3, seven_uniform},
                                         Case{"seven_skewed_p2", 2, seven_skewed}, Case{"seven_skewed_p3", 3, seven_skewed},
                                         Case{"seven_reversed_p2", 2, seven_skewed_reversed},
                                         Case{"seven_reversed_p3", 3, seven_skewed_reversed},
                                         Case{"single_skewed_p2", 2, skewed_single, 0}, Case{"single_skewed_p3", 3, skewed_single, 0}),
                         [](const testing::TestParamInfo<Case>& info) { return info.param.name; });

}  // namespace
