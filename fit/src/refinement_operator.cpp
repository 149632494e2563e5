// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/fit/refinement_operator.h"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

namespace ballmap {

namespace {

// The coarse basis refined as TensorVolume::refine_uniform(direction) does, and the dense R.
BSplineBasis refined_basis(const BSplineBasis& coarse, Eigen::MatrixXd* R) {
  BSplineBasis b = coarse;
  Eigen::MatrixXd P = Eigen::MatrixXd::Identity(coarse.count(), coarse.count());  // row i: the coefficients of N_i
  const std::vector<double> breaks = coarse.breakpoints();
  for (size_t e = 0; e + 1 < breaks.size(); ++e) P = b.insert_knot(0.5 * (breaks[e] + breaks[e + 1]), P);
  if (R) *R = std::move(P);
  return b;
}

}  // namespace

Eigen::SparseMatrix<double> uniform_refinement_matrix(const BSplineBasis& coarse) {
  Eigen::MatrixXd R;
  refined_basis(coarse, &R);
  return R.sparseView();
}

Eigen::SparseMatrix<double, Eigen::RowMajor> multipatch_prolongation(const Multipatch& coarse, const MultipatchDofs& coarse_dofs,
                                                                     const Multipatch& fine, const MultipatchDofs& fine_dofs) {
  if (coarse.patches.size() != fine.patches.size())
    throw std::invalid_argument("prolongation: " + std::to_string(coarse.patches.size()) + " coarse and " +
                                std::to_string(fine.patches.size()) + " fine patches");
  // Rows are built once each (their first patch), in no global order: kept per row, then
  // written as compressed rows with their columns sorted.
  std::vector<std::vector<std::pair<int, double>>> rows_of(fine_dofs.count);
  for (size_t pi = 0; pi < coarse.patches.size(); ++pi) {
    const TensorVolume &C = coarse.patches[pi], &F = fine.patches[pi];
    std::array<Eigen::MatrixXd, 3> R;  // dense: a few dozen functions per direction
    for (int d = 0; d < 3; ++d) {
      const BSplineBasis b = refined_basis(C.bases[d], &R[d]);
      if (b.degree() != F.bases[d].degree() || b.knots() != F.bases[d].knots())
        throw std::invalid_argument("prolongation: direction " + std::to_string(d) + " of patch " + std::to_string(pi) +
                                    " is not the coarse basis refined uniformly once");
    }
    // Per direction and fine index: the coarse indices and values of R's nonzeros in that row.
    std::array<std::vector<std::vector<std::pair<int, double>>>, 3> rows;
    for (int d = 0; d < 3; ++d) {
      rows[d].resize(R[d].rows());
      for (int i = 0; i < R[d].rows(); ++i)
        for (int j = 0; j < R[d].cols(); ++j)
          if (R[d](i, j) != 0) rows[d][i].emplace_back(j, R[d](i, j));
    }
    for (int k = 0; k < F.count(2); ++k)
      for (int j = 0; j < F.count(1); ++j)
        for (int i = 0; i < F.count(0); ++i) {
          std::vector<std::pair<int, double>>& row = rows_of[fine_dofs.global[pi][F.index(i, j, k)]];
          if (!row.empty()) continue;  // set by an earlier patch
          for (const auto& [kc, w] : rows[2][k])
            for (const auto& [jc, v] : rows[1][j])
              for (const auto& [ic, u] : rows[0][i]) row.emplace_back(coarse_dofs.global[pi][C.index(ic, jc, kc)], u * v * w);
          std::sort(row.begin(), row.end());
        }
  }
  Eigen::SparseMatrix<double, Eigen::RowMajor> P(fine_dofs.count, coarse_dofs.count);
  long nnz = 0;
  for (const auto& row : rows_of) nnz += static_cast<long>(row.size());
  P.resizeNonZeros(nnz);
  P.outerIndexPtr()[0] = 0;
  for (int g = 0; g < fine_dofs.count; ++g) {
    int k = P.outerIndexPtr()[g];
    for (const auto& [c, value] : rows_of[g]) {
      P.innerIndexPtr()[k] = c;
      P.valuePtr()[k++] = value;
    }
    P.outerIndexPtr()[g + 1] = k;
    std::vector<std::pair<int, double>>().swap(rows_of[g]);
  }
  return P;
}

}  // namespace ballmap
