// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/param/harmonic_map.h"

#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/CholmodSupport>
#include <Eigen/Geometry>

#include "ballmap/core/boundary.h"
#include "ballmap/core/error.h"
#include "ballmap/core/geometry.h"
#include "ballmap/core/orientation.h"

namespace ballmap {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// The off-diagonal entries ∫_t ∇φ_i·∇φ_j of one tet's stiffness matrix, in kTetEdges order.
// With n_k the outward normal of the face opposite vertex k, of length twice its area, and
// det = 6·vol (positive orientation), ∇φ_k = -n_k / det, so the entry is
// vol·∇φ_i·∇φ_j = n_i·n_j / (6·det); |det| makes it independent of the orientation. Since n_i × n_j = det·(p_l - p_k) for the opposite
// edge kl, cot θ_kl = -n_i·n_j / (|det|·l_kl) and the entry is -(1/6)·l_kl·cot θ_kl (eq. 9).
Eigen::Matrix<double, 6, 1> tet_stiffness(const TetMesh& mesh, int t) {
  Eigen::Vector3d p[4];
  for (int k = 0; k < 4; ++k) p[k] = mesh.V.row(mesh.T(t, k)).transpose();
  const double det = (p[1] - p[0]).dot((p[2] - p[0]).cross(p[3] - p[0]));
  if (det == 0)
    throw InputError("", "tet " + std::to_string(t) +
                             " has zero volume: its cotangent weights (eq. 9) are undefined");
  Eigen::Vector3d n[4];
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector3d& x = p[kTetFaces[k][0]];
    n[k] = (p[kTetFaces[k][1]] - x).cross(p[kTetFaces[k][2]] - x);
  }
  Eigen::Matrix<double, 6, 1> entry;
  for (int e = 0; e < 6; ++e) entry[e] = n[kTetEdges[e][0]].dot(n[kTetEdges[e][1]]) / (6 * std::abs(det));
  return entry;
}

void check_boundary_input(const TetMesh& mesh, const std::vector<int>& boundary_vertices,
                          const RowMatrixX3d& boundary_positions, std::vector<int>& boundary_index) {
  if (static_cast<Eigen::Index>(boundary_vertices.size()) != boundary_positions.rows())
    throw std::invalid_argument("harmonic_map: " + std::to_string(boundary_vertices.size()) +
                                " boundary vertices but " + std::to_string(boundary_positions.rows()) +
                                " boundary positions");
  boundary_index.assign(mesh.num_vertices(), -1);
  for (size_t b = 0; b < boundary_vertices.size(); ++b) {
    const int v = boundary_vertices[b];
    if (v < 0 || v >= mesh.num_vertices())
      throw std::invalid_argument("harmonic_map: boundary vertex " + std::to_string(v) + " is not a mesh vertex (0.." +
                                  std::to_string(mesh.num_vertices() - 1) + ")");
    if (boundary_index[v] >= 0)
      throw std::invalid_argument("harmonic_map: boundary vertex " + std::to_string(v) + " is listed twice");
    boundary_index[v] = static_cast<int>(b);
  }
}

}  // namespace

Eigen::SparseMatrix<double> cotangent_laplacian(const TetMesh& mesh) {
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(16 * static_cast<size_t>(mesh.num_tets()));
  for (int t = 0; t < mesh.num_tets(); ++t) {
    const Eigen::Matrix<double, 6, 1> entry = tet_stiffness(mesh, t);
    double diagonal[4] = {0, 0, 0, 0};
    for (int e = 0; e < 6; ++e) {
      const int i = kTetEdges[e][0], j = kTetEdges[e][1];
      triplets.emplace_back(mesh.T(t, i), mesh.T(t, j), entry[e]);
      triplets.emplace_back(mesh.T(t, j), mesh.T(t, i), entry[e]);
      diagonal[i] -= entry[e];
      diagonal[j] -= entry[e];
    }
    // Σ_k ∇φ_k = 0, so the diagonal entry is minus the sum of its row's off-diagonal entries.
    for (int k = 0; k < 4; ++k) triplets.emplace_back(mesh.T(t, k), mesh.T(t, k), diagonal[k]);
  }
  Eigen::SparseMatrix<double> L(mesh.num_vertices(), mesh.num_vertices());
  L.setFromTriplets(triplets.begin(), triplets.end());
  return L;
}

HarmonicMapResult harmonic_map(const TetMesh& mesh, const std::vector<int>& boundary_vertices,
                               const RowMatrixX3d& boundary_positions) {
  const Clock::time_point start = Clock::now();
  std::vector<int> boundary_index;
  check_boundary_input(mesh, boundary_vertices, boundary_positions, boundary_index);
  std::vector<int> interior_index(mesh.num_vertices(), -1), interior_vertex;
  for (int v = 0; v < mesh.num_vertices(); ++v)
    if (boundary_index[v] < 0) {
      interior_index[v] = static_cast<int>(interior_vertex.size());
      interior_vertex.push_back(v);
    }
  const int num_interior = static_cast<int>(interior_vertex.size());

  // Eq. 25 at the interior vertices, the boundary values moved to the right-hand side:
  // L_II X_I = -L_IB X_B. Only the lower triangle of L_II is kept (CHOLMOD reads that one).
  const Eigen::SparseMatrix<double> L = cotangent_laplacian(mesh);
  std::vector<Eigen::Triplet<double>> interior_block;
  interior_block.reserve(L.nonZeros());
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(num_interior, 3);
  for (int col = 0; col < L.outerSize(); ++col)
    for (Eigen::SparseMatrix<double>::InnerIterator it(L, col); it; ++it) {
      const int i = interior_index[it.row()];
      if (i < 0) continue;
      if (interior_index[col] >= 0) {
        if (it.row() >= col) interior_block.emplace_back(i, interior_index[col], it.value());
      } else {
        rhs.row(i) -= it.value() * boundary_positions.row(boundary_index[col]);
      }
    }
  Eigen::SparseMatrix<double> L_II(num_interior, num_interior);
  L_II.setFromTriplets(interior_block.begin(), interior_block.end());

  HarmonicMapResult result;
  result.assembly_seconds = seconds_since(start);
  const Clock::time_point solve_start = Clock::now();
  result.X.resize(mesh.num_vertices(), 3);
  for (size_t b = 0; b < boundary_vertices.size(); ++b) result.X.row(boundary_vertices[b]) = boundary_positions.row(b);
  if (num_interior > 0) {
    Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>, Eigen::Lower> cholesky;
    cholesky.cholmod().print = 0;  // failures are reported by the exception below, not on stderr
    cholesky.compute(L_II);
    if (cholesky.info() != Eigen::Success)
      throw std::runtime_error(
          "harmonic_map: the interior Laplacian is not positive definite (a component without boundary "
          "vertices, or a vertex in no tet?)");
    const Eigen::MatrixXd X_I = cholesky.solve(rhs);
    if (cholesky.info() != Eigen::Success) throw std::runtime_error("harmonic_map: the Cholesky solve failed");
    for (int i = 0; i < num_interior; ++i) result.X.row(interior_vertex[i]) = X_I.row(i);
  }
  result.solve_seconds = seconds_since(solve_start);
  result.inverted_tets = static_cast<int>(inverted_tets(mesh.T, result.X).size());
  result.seconds = seconds_since(start);
  return result;
}

}  // namespace ballmap
