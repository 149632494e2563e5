// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/fit/interpolate.h"

#include <Eigen/LU>

namespace ballmap {

TensorVolume interpolate(const std::array<BSplineBasis, 3>& bases,
                         const std::function<Eigen::Vector3d(const Eigen::Vector3d&)>& f) {
  std::array<Eigen::VectorXd, 3> g;
  std::array<Eigen::PartialPivLU<Eigen::MatrixXd>, 3> collocation;
  for (int d = 0; d < 3; ++d) {
    const BSplineBasis& b = bases[d];
    g[d] = b.greville();
    const int n = b.count(), p = b.degree();
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
    for (int r = 0; r < n; ++r) {
      const int s = b.span(g[d](r));
      A.block(r, s - p, 1, p + 1) = b.values(s, g[d](r)).transpose();
    }
    collocation[d].compute(A);
  }
  const std::array<int, 3> n{bases[0].count(), bases[1].count(), bases[2].count()};
  TensorVolume V(bases, Eigen::Matrix<double, Eigen::Dynamic, 3>(n[0] * n[1] * n[2], 3));
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i) V.control.row(V.index(i, j, k)) = f({g[0](i), g[1](j), g[2](k)}).transpose();
  // Solve (A_w ⊗ A_v ⊗ A_u) c = data one direction at a time, on every line of that direction.
  for (int d = 0; d < 3; ++d) {
    const int d1 = (d + 1) % 3, d2 = (d + 2) % 3;
    Eigen::MatrixXd line(n[d], 3);
    std::array<int, 3> ijk;
    for (ijk[d2] = 0; ijk[d2] < n[d2]; ++ijk[d2])
      for (ijk[d1] = 0; ijk[d1] < n[d1]; ++ijk[d1]) {
        for (ijk[d] = 0; ijk[d] < n[d]; ++ijk[d]) line.row(ijk[d]) = V.control.row(V.index(ijk[0], ijk[1], ijk[2]));
        line = collocation[d].solve(line);
        for (ijk[d] = 0; ijk[d] < n[d]; ++ijk[d]) V.control.row(V.index(ijk[0], ijk[1], ijk[2])) = line.row(ijk[d]);
      }
  }
  return V;
}

}  // namespace ballmap
