// SPDX-License-Identifier: GPL-3.0-or-later
// The OMT's incomplete Cholesky preconditioner: IC(0) matches A on its pattern, MIC(1) keeps A's row
// sums, no fill means the exact factor, breakdown falls back to IC(0), bad input throws.
#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/SparseCore>

#include "incomplete_cholesky.h"

using ballmap::detail::IncompleteCholesky;
using Eigen::MatrixXd;
using Eigen::VectorXd;
using SparseMatrix = Eigen::SparseMatrix<double>;

namespace {

// The lower triangle of the graph Laplacian of an m × m grid with edge weights 1 + (i + 2j) % 3,
// plus `shift` on every diagonal entry and `ground` on the first one.
SparseMatrix grid_laplacian(int m, double shift, double ground) {
  const int n = m * m;
  std::vector<Eigen::Triplet<double>> t;
  VectorXd diagonal = VectorXd::Constant(n, shift);
  diagonal[0] += ground;
  auto edge = [&](int a, int b, double w) {
    t.emplace_back(std::max(a, b), std::min(a, b), -w);
    diagonal[a] += w;
    diagonal[b] += w;
  };
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) {
      const double w = 1 + (i + 2 * j) % 3;
      if (i + 1 < m) edge(i * m + j, (i + 1) * m + j, w);
      if (j + 1 < m) edge(i * m + j, i * m + j + 1, w + 0.5);
    }
  for (int u = 0; u < n; ++u) t.emplace_back(u, u, diagonal[u]);
  SparseMatrix lower(n, n);
  lower.setFromTriplets(t.begin(), t.end());
  return lower;
}

MatrixXd full(const SparseMatrix& lower) {
  const MatrixXd l = MatrixXd(lower);
  return l + l.transpose() - MatrixXd(l.diagonal().asDiagonal());
}

// L Lᵀ, as the inverse of the preconditioner's solves of the unit vectors.
MatrixXd factor_product(const IncompleteCholesky& ic, int n) {
  MatrixXd inverse(n, n);
  VectorXd x(n);
  for (int j = 0; j < n; ++j) {
    ic.solve(VectorXd::Unit(n, j), x);
    inverse.col(j) = x;
  }
  return inverse.inverse();
}

}  // namespace

TEST(IncompleteCholesky, WithoutFillItIsTheCholeskyFactor) {
  // A path graph: its Cholesky factor has no fill, so nothing is dropped and (L Lᵀ)⁻¹ = A⁻¹.
  const int n = 30;
  std::vector<Eigen::Triplet<double>> t;
  for (int u = 0; u < n; ++u) {
    t.emplace_back(u, u, 2.5 + u % 3);
    if (u + 1 < n) t.emplace_back(u + 1, u, -1.0 - u % 2);
  }
  SparseMatrix path(n, n);
  path.setFromTriplets(t.begin(), t.end());
  const VectorXd b = VectorXd::LinSpaced(n, -1, 2);
  const VectorXd exact = full(path).llt().solve(b);
  for (double omega : {0.0, 0.9, 1.0}) {
    VectorXd x;
    IncompleteCholesky(path, omega).solve(b, x);
    EXPECT_LT((x - exact).cwiseAbs().maxCoeff(), 1e-12 * exact.cwiseAbs().maxCoeff()) << "omega " << omega;
  }
}

TEST(IncompleteCholesky, IcZeroMatchesTheMatrixOnItsPattern) {
  const SparseMatrix lower = grid_laplacian(7, 0.01, 1);
  const MatrixXd a = full(lower), llt = factor_product(IncompleteCholesky(lower, 0), 49);
  double worst = 0, off_pattern = 0;
  for (int i = 0; i < 49; ++i)
    for (int j = 0; j < 49; ++j)
      (a(i, j) != 0 ? worst : off_pattern) = std::max(a(i, j) != 0 ? worst : off_pattern, std::abs(llt(i, j) - a(i, j)));
  EXPECT_LT(worst, 1e-10);
  EXPECT_GT(off_pattern, 1e-3);  // the dropped fill: L Lᵀ is not A
}

TEST(IncompleteCholesky, ModifiedKeepsTheRowSums) {
  const SparseMatrix lower = grid_laplacian(7, 0.01, 1);
  const MatrixXd a = full(lower);
  const VectorXd ones = VectorXd::Ones(49);
  for (double omega : {0.0, 0.5, 1.0}) {
    const MatrixXd llt = factor_product(IncompleteCholesky(lower, omega), 49);
    // (L Lᵀ - A) 1: the dropped fill moved onto the diagonal in full only for ω = 1.
    const double defect = ((llt - a) * ones).cwiseAbs().maxCoeff();
    if (omega == 1) EXPECT_LT(defect, 1e-10);
    else EXPECT_GT(defect, 1e-3) << "omega " << omega;
  }
}

TEST(IncompleteCholesky, BreakdownFallsBackToIcZero) {
  // A grid Laplacian with zero row sums: MIC(1) keeps them, so its last pivot is that of a singular
  // matrix, zero up to rounding; IC(0) drops fill entries (which are <= 0), and its pivots stay
  // positive. The factor is IC(0)'s then.
  const int m = 6, n = m * m;
  const SparseMatrix lower = grid_laplacian(m, 0, 0);
  const IncompleteCholesky ic(lower, 1);
  EXPECT_EQ(ic.omega(), 0);
  const IncompleteCholesky ic0(lower, 0);
  VectorXd x, x0;
  const VectorXd b = VectorXd::LinSpaced(n, -1, 1);
  ic.solve(b, x);
  ic0.solve(b, x0);
  EXPECT_EQ(x, x0);
  EXPECT_EQ(IncompleteCholesky(grid_laplacian(m, 0, 1), 1).omega(), 1);  // grounded: no breakdown
}

TEST(IncompleteCholesky, RejectsBadInput) {
  SparseMatrix indefinite(2, 2);
  indefinite.insert(0, 0) = 1;
  indefinite.insert(1, 0) = -2;
  indefinite.insert(1, 1) = 1;
  EXPECT_THROW(IncompleteCholesky(indefinite, 0.9), std::invalid_argument);
  SparseMatrix no_diagonal(2, 2);
  no_diagonal.insert(0, 0) = 1;
  no_diagonal.insert(1, 0) = -0.5;
  no_diagonal.makeCompressed();
  EXPECT_THROW(IncompleteCholesky(no_diagonal, 0.9), std::invalid_argument);
}
