// SPDX-License-Identifier: GPL-3.0-or-later
#include "incomplete_cholesky.h"

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace ballmap::detail {

namespace {

// A pivot below this fraction of its diagonal entry of A is a breakdown: cancellation has left
// only rounding in it (a factor ω near 1 on a nearly singular A).
constexpr double kPivotFloor = 1e-12;

}  // namespace

IncompleteCholesky::IncompleteCholesky(const Eigen::SparseMatrix<double>& lower, double omega) : omega_(omega) {
  if (factorize(lower, omega)) return;
  omega_ = 0;
  if (!(omega > 0 && factorize(lower, 0)))
    throw std::invalid_argument("IncompleteCholesky: the matrix is not a positive definite M-matrix");
}

// Right-looking, column by column: column j is scaled by its pivot, then each pair of its entries
// (i, k), i >= k > j, updates A_ik if (i, k) is in the pattern, and else moves ω L_ij L_kj off
// both diagonals A_ii and A_kk.
bool IncompleteCholesky::factorize(const Eigen::SparseMatrix<double>& lower, double omega) {
  L_ = lower;
  L_.makeCompressed();
  const int n = static_cast<int>(L_.cols());
  double* value = L_.valuePtr();
  const int* row = L_.innerIndexPtr();
  const int* start = L_.outerIndexPtr();
  for (int j = 0; j < n; ++j)
    if (start[j] == start[j + 1] || row[start[j]] != j)
      throw std::invalid_argument("IncompleteCholesky: diagonal entry " + std::to_string(j) + " is not stored");
  std::vector<double> diagonal(n);
  for (int j = 0; j < n; ++j) diagonal[j] = value[start[j]];
  std::vector<int> slot(n, -1);  // slot[i]: where A_ik is stored in the column k at hand
  for (int j = 0; j < n; ++j) {
    const int first = start[j], end = start[j + 1];
    if (!(value[first] > kPivotFloor * diagonal[j])) return false;
    const double pivot = std::sqrt(value[first]);
    value[first] = pivot;
    for (int p = first + 1; p < end; ++p) value[p] /= pivot;
    for (int q = first + 1; q < end; ++q) {
      const int k = row[q];
      for (int t = start[k]; t < start[k + 1]; ++t) slot[row[t]] = t;
      for (int p = q; p < end; ++p) {
        const double fill = value[p] * value[q];
        if (slot[row[p]] >= 0) {
          value[slot[row[p]]] -= fill;
        } else {
          value[start[row[p]]] -= omega * fill;
          value[start[k]] -= omega * fill;
        }
      }
      for (int t = start[k]; t < start[k + 1]; ++t) slot[row[t]] = -1;
    }
  }
  return true;
}

void IncompleteCholesky::solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) const {
  const int n = static_cast<int>(L_.cols());
  const double* value = L_.valuePtr();
  const int* row = L_.innerIndexPtr();
  const int* start = L_.outerIndexPtr();
  x = b;
  for (int j = 0; j < n; ++j) {  // L y = b
    x[j] /= value[start[j]];
    for (int p = start[j] + 1; p < start[j + 1]; ++p) x[row[p]] -= value[p] * x[j];
  }
  for (int j = n - 1; j >= 0; --j) {  // Lᵀ x = y
    double s = x[j];
    for (int p = start[j] + 1; p < start[j + 1]; ++p) s -= value[p] * x[row[p]];
    x[j] = s / value[start[j]];
  }
}

}  // namespace ballmap::detail
