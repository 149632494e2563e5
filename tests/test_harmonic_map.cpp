// SPDX-License-Identifier: GPL-3.0-or-later
// The volumetric harmonic map (Alg. 2): the cotangent Laplacian of eq. 9 as the FEM stiffness
// matrix, and the Dirichlet problem of eq. 25 solved by CHOLMOD.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <string>

#include <Eigen/LU>

#include "ballmap/core/boundary.h"
#include "ballmap/core/error.h"
#include "ballmap/core/geometry.h"
#include "ballmap/core/normalize.h"
#include "ballmap/examples/shapes.h"
#include "ballmap/io/mesh_io.h"
#include "ballmap/param/harmonic_map.h"
#include "test_meshes.h"

using namespace ballmap;
using ballmap::testing::corner_tet;
using ballmap::testing::cube_grid;

namespace {

const TetMesh& example(const std::string& name) {
  static const TetMesh ball = make_example("ball"), ellipsoid = make_example("ellipsoid");
  return name == "ball" ? ball : ellipsoid;
}

// A cube grid with its interior vertices jittered: tets of many shapes, all positive.
TetMesh jittered_grid() {
  TetMesh m = cube_grid(4, 3, 3);
  for (int v = 0; v < m.num_vertices(); ++v)
    m.V.row(v) += 0.06 * Eigen::RowVector3d(std::sin(3.1 * v), std::cos(1.7 * v), std::sin(0.9 * v + 1));
  return m;
}

std::vector<int> boundary_of(const TetMesh& m) { return boundary_vertices(boundary_faces(m.T)); }

RowMatrixX3d rows_of(const RowMatrixX3d& X, const std::vector<int>& rows) {
  RowMatrixX3d out(rows.size(), 3);
  for (size_t i = 0; i < rows.size(); ++i) out.row(i) = X.row(rows[i]);
  return out;
}

std::vector<char> boundary_mask(const TetMesh& m) {
  std::vector<char> mask(m.num_vertices(), 0);
  for (int v : boundary_of(m)) mask[v] = 1;
  return mask;
}

// ∫|∇f|² of the piecewise linear interpolant of f, tet by tet: on each tet, the gradient g
// solves [p1-p0; p2-p0; p3-p0] g = [f1-f0; f2-f0; f3-f0].
double dirichlet_energy(const TetMesh& m, const Eigen::VectorXd& f) {
  double energy = 0;
  for (int t = 0; t < m.num_tets(); ++t) {
    Eigen::Matrix3d edges;
    Eigen::Vector3d rise;
    for (int k = 1; k < 4; ++k) {
      edges.row(k - 1) = m.V.row(m.T(t, k)) - m.V.row(m.T(t, 0));
      rise[k - 1] = f[m.T(t, k)] - f[m.T(t, 0)];
    }
    const Eigen::Vector3d gradient = edges.partialPivLu().solve(rise);
    energy += std::abs(edges.determinant()) / 6 * gradient.squaredNorm();
  }
  return energy;
}

double map_energy(const TetMesh& m, const RowMatrixX3d& X) {
  double e = 0;
  for (int c = 0; c < 3; ++c) e += dirichlet_energy(m, X.col(c));
  return e;
}

Eigen::Matrix3d some_affine_matrix() {
  Eigen::Matrix3d A;
  A << 0.9, 0.3, -0.2, -0.1, 1.4, 0.25, 0.35, 0.05, 0.7;
  return A;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// The cotangent Laplacian (eq. 9)

TEST(CotangentLaplacian, CornerTetIsTheFemStiffnessMatrix) {
  // ∇φ_0 = -(1,1,1), ∇φ_k = e_k, volume 1/6: L = (1/6) [3 -1 -1 -1; -1 1 0 0; ...].
  const Eigen::MatrixXd L = Eigen::MatrixXd(cotangent_laplacian(corner_tet()));
  Eigen::Matrix4d expected;
  expected << 3, -1, -1, -1, -1, 1, 0, 0, -1, 0, 1, 0, -1, 0, 0, 1;
  EXPECT_LT((L - expected / 6).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(CotangentLaplacian, WeightIsOneSixthOppositeEdgeLengthTimesCotangent) {
  // Eq. 9 with the factor 1/6 (the paper writes 1/12): k_uv = (1/6) l_wt cot θ_wt.
  TetMesh m;
  m.V.resize(4, 3);
  m.V << 0.1, -0.2, 0.05, 1.3, 0.1, -0.1, 0.4, 1.1, 0.2, 0.3, 0.35, 0.9;
  m.T.resize(1, 4);
  m.T << 0, 1, 2, 3;
  ASSERT_GT(tet_volumes(m)[0], 0);
  const Eigen::MatrixXd L = Eigen::MatrixXd(cotangent_laplacian(m));
  const Eigen::Matrix<double, 1, 6> angle = dihedral_angles(m).row(0);
  for (int e = 0; e < 6; ++e) {
    const int i = kTetEdges[e][0], j = kTetEdges[e][1];
    const int opposite = 5 - e;  // kTetEdges pairs edge e with its opposite edge 5 - e
    const int k = kTetEdges[opposite][0], l = kTetEdges[opposite][1];
    const double length = (m.V.row(k) - m.V.row(l)).norm();
    EXPECT_NEAR(-L(i, j), length / std::tan(angle[opposite]) / 6, 1e-14) << "edge " << i << j;
  }
}

TEST(CotangentLaplacian, SymmetricRowsSumToZero) {
  const Eigen::SparseMatrix<double> L = cotangent_laplacian(example("ellipsoid"));
  const Eigen::SparseMatrix<double> Lt = L.transpose();
  EXPECT_EQ((L - Lt).norm(), 0);
  const Eigen::VectorXd row_sums = L * Eigen::VectorXd::Ones(L.cols());
  EXPECT_LT(row_sums.cwiseAbs().maxCoeff(), 1e-13 * L.diagonal().maxCoeff());
  EXPECT_GT(L.diagonal().minCoeff(), 0);
}

TEST(CotangentLaplacian, LinearFunctionsAreHarmonicInside) {
  for (const TetMesh& m : {jittered_grid(), example("ball"), example("ellipsoid")}) {
    const Eigen::SparseMatrix<double> L = cotangent_laplacian(m);
    const std::vector<char> on_boundary = boundary_mask(m);
    const Eigen::VectorXd f = m.V * Eigen::Vector3d(0.7, -1.3, 2.1) + Eigen::VectorXd::Constant(m.num_vertices(), 0.4);
    const Eigen::VectorXd Lf = L * f;
    double interior_max = 0, boundary_max = 0;
    for (int v = 0; v < m.num_vertices(); ++v)
      (on_boundary[v] ? boundary_max : interior_max) = std::max(on_boundary[v] ? boundary_max : interior_max,
                                                                std::abs(Lf[v]));
    EXPECT_LT(interior_max, 1e-12) << m.num_vertices() << " vertices";
    EXPECT_GT(boundary_max, 1e-3);  // at the boundary, L f is the flux of ∇f, not zero
  }
}

TEST(CotangentLaplacian, QuadraticFormIsDirichletEnergy) {
  for (const TetMesh& m : {jittered_grid(), example("ellipsoid")}) {
    const Eigen::SparseMatrix<double> L = cotangent_laplacian(m);
    Eigen::VectorXd f(m.num_vertices());
    for (int v = 0; v < m.num_vertices(); ++v) f[v] = std::sin(2.3 * v) + m.V(v, 0) * m.V(v, 1);
    const double energy = dirichlet_energy(m, f);
    EXPECT_NEAR(f.dot(L * f), energy, 1e-11 * energy);
  }
}

TEST(CotangentLaplacian, IndependentOfTetOrientation) {
  const TetMesh m = jittered_grid();
  TetMesh flipped = m;
  for (int t = 0; t < m.num_tets(); t += 3) std::swap(flipped.T(t, 1), flipped.T(t, 2));
  EXPECT_LT((cotangent_laplacian(m) - cotangent_laplacian(flipped)).norm(), 1e-13);
}

TEST(CotangentLaplacian, ZeroVolumeTetIsAnInputError) {
  TetMesh m = corner_tet();
  m.V.row(3) << 0.3, 0.3, 0;
  EXPECT_THROW(cotangent_laplacian(m), InputError);
}

// ---------------------------------------------------------------------------------------------
// The harmonic map (eq. 25)

TEST(HarmonicMap, ReproducesAffineMaps) {
  const Eigen::Matrix3d A = some_affine_matrix();
  const Eigen::RowVector3d b(0.3, -0.7, 0.2);
  for (const std::string name : {"ball", "ellipsoid"}) {
    const TetMesh& m = example(name);
    const std::vector<int> boundary = boundary_of(m);
    const RowMatrixX3d affine = (m.V * A.transpose()).rowwise() + b;
    const HarmonicMapResult h = harmonic_map(m, boundary, rows_of(affine, boundary));
    EXPECT_LT((h.X - affine).cwiseAbs().maxCoeff(), 1e-10) << name;
    EXPECT_EQ(h.inverted_tets, 0) << name;  // det A > 0 keeps every tet positive
    EXPECT_GT(h.seconds, 0);
    EXPECT_LE(h.assembly_seconds + h.solve_seconds, h.seconds);
  }
}

TEST(HarmonicMap, RadialProjectionOfABallIsNearlyTheIdentity) {
  const TetMesh m = normalized(example("ball"));
  const std::vector<int> boundary = boundary_of(m);
  RowMatrixX3d sphere = rows_of(m.V, boundary);
  sphere.rowwise().normalize();
  const HarmonicMapResult h = harmonic_map(m, boundary, sphere);
  EXPECT_EQ(h.inverted_tets, 0);
  EXPECT_EQ(rows_of(h.X, boundary), sphere);
  // The normalized mesh's boundary lies within 2% of the unit sphere; the map moves no vertex
  // much further than the boundary moves, and all images stay inside the unit ball.
  const double boundary_move = (rows_of(m.V, boundary) - sphere).rowwise().norm().maxCoeff();
  EXPECT_LT(boundary_move, 0.02);
  EXPECT_LT((h.X - m.V).rowwise().norm().maxCoeff(), 1.5 * boundary_move);
  EXPECT_LE(h.X.rowwise().norm().maxCoeff(), 1 + 1e-12);
}

TEST(HarmonicMap, MinimizesTheDirichletEnergy) {
  const TetMesh& m = example("ellipsoid");
  const std::vector<int> boundary = boundary_of(m);
  RowMatrixX3d sphere = rows_of(m.V, boundary);
  sphere.rowwise().normalize();
  const HarmonicMapResult h = harmonic_map(m, boundary, sphere);
  const double energy = map_energy(m, h.X);
  const std::vector<char> on_boundary = boundary_mask(m);
  int tried = 0;
  for (int v = 0; v < m.num_vertices() && tried < 5; v += 97) {
    if (on_boundary[v]) continue;
    ++tried;
    for (int c = 0; c < 3; ++c)
      for (double delta : {1e-3, -1e-3}) {
        RowMatrixX3d X = h.X;
        X(v, c) += delta;
        EXPECT_GT(map_energy(m, X), energy) << "vertex " << v << " coordinate " << c << " by " << delta;
      }
  }
  EXPECT_EQ(tried, 5);
  // The interior rows of L X vanish: the Euler–Lagrange equations of the energy (eq. 11).
  const Eigen::MatrixXd LX = cotangent_laplacian(m) * h.X;
  for (int v = 0; v < m.num_vertices(); ++v)
    if (!on_boundary[v]) {
      EXPECT_LT(LX.row(v).norm(), 1e-11) << "vertex " << v;
    }
}

TEST(HarmonicMap, IsDeterministic) {
  const TetMesh& m = example("ellipsoid");
  const std::vector<int> boundary = boundary_of(m);
  RowMatrixX3d sphere = rows_of(m.V, boundary);
  sphere.rowwise().normalize();
  const HarmonicMapResult first = harmonic_map(m, boundary, sphere), second = harmonic_map(m, boundary, sphere);
  EXPECT_EQ(first.X, second.X);
  EXPECT_EQ(first.inverted_tets, second.inverted_tets);
}

TEST(HarmonicMap, CountsInvertedTets) {
  // Mirroring the boundary values mirrors the whole (linear) solution: every tet inverts.
  const TetMesh& m = example("ball");
  const std::vector<int> boundary = boundary_of(m);
  RowMatrixX3d mirrored = rows_of(m.V, boundary);
  mirrored.col(2) *= -1;
  EXPECT_EQ(harmonic_map(m, boundary, mirrored).inverted_tets, m.num_tets());
}

TEST(HarmonicMap, RejectsBadBoundaryInput) {
  const TetMesh m = jittered_grid();
  const std::vector<int> boundary = boundary_of(m);
  const RowMatrixX3d positions = rows_of(m.V, boundary);
  EXPECT_THROW(harmonic_map(m, boundary, positions.topRows(3)), std::invalid_argument);
  std::vector<int> repeated = boundary;
  repeated[1] = repeated[0];
  EXPECT_THROW(harmonic_map(m, repeated, positions), std::invalid_argument);
  std::vector<int> outside = boundary;
  outside.back() = m.num_vertices();
  EXPECT_THROW(harmonic_map(m, outside, positions), std::invalid_argument);
  // Without boundary vertices, L_II is the singular Laplacian itself.
  EXPECT_THROW(harmonic_map(m, {}, RowMatrixX3d(0, 3)), std::runtime_error);
}

TEST(HarmonicMap, RealModelWithRadialBoundary) {
  const std::string path = std::string(BALLMAP_SHARED_DATA) + "/tets/david_head_S.mesh";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " not found";
  const TetMesh m = normalized(read_mesh(path).mesh);
  const std::vector<int> boundary = boundary_of(m);
  RowMatrixX3d sphere = rows_of(m.V, boundary);
  sphere.rowwise().normalize();
  const HarmonicMapResult h = harmonic_map(m, boundary, sphere);
  EXPECT_EQ(rows_of(h.X, boundary), sphere);
  // Inside the ball: the discrete maximum principle holds on this mesh (it is not guaranteed
  // where cotangent weights are negative).
  EXPECT_LE(h.X.rowwise().norm().maxCoeff(), 1 + 1e-12);
  EXPECT_LT(h.inverted_tets, m.num_tets() / 10);
  RecordProperty("tets", m.num_tets());
  RecordProperty("inverted_tets", h.inverted_tets);
  RecordProperty("assembly_seconds", std::to_string(h.assembly_seconds));
  RecordProperty("solve_seconds", std::to_string(h.solve_seconds));
}
