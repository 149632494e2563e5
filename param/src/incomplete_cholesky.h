// SPDX-License-Identifier: GPL-3.0-or-later
// The relaxed modified incomplete Cholesky factorization of a sparse M-matrix on its own pattern:
// the preconditioner of the conjugate gradients for the OMT's Newton systems (eq. 27).
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>

namespace ballmap::detail {

// L Lᵀ ≈ A with L on the lower pattern of A: the incomplete Cholesky factorization IC(0)
// (Meijerink and van der Vorst, Math. Comp. 31, 1977) in which ω times each dropped fill-in entry
// is moved onto the two diagonal entries of its row and column (relaxed MIC; Axelsson and Lindskog,
// Numer. Math. 48, 1986; ω = 1 keeps the row sums of A, Gustafsson, BIT 18, 1978).
class IncompleteCholesky {
 public:
  // lower: the lower triangle of a symmetric positive definite A whose off-diagonal entries are
  // <= 0 (an M-matrix, e.g. a graph Laplacian plus a positive diagonal), compressed columns with
  // sorted rows and every diagonal entry stored; 0 <= omega <= 1. If a pivot comes out below 1e-12
  // of its diagonal entry (ω near 1 on a nearly singular A), the factorization is redone with
  // ω = 0, which does not break down on a nonsingular M-matrix. Throws std::invalid_argument if a diagonal entry is missing or A is not positive
  // definite even so.
  IncompleteCholesky(const Eigen::SparseMatrix<double>& lower, double omega);

  // x = (L Lᵀ)⁻¹ b; b.size() must be A's size.
  void solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) const;

  // The ω of the factorization: the one asked for, or 0 after a breakdown.
  double omega() const { return omega_; }

 private:
  bool factorize(const Eigen::SparseMatrix<double>& lower, double omega);

  Eigen::SparseMatrix<double> L_;
  double omega_ = 0;
};

}  // namespace ballmap::detail
