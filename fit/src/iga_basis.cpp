// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/fit/iga_basis.h"

#include <Eigen/LU>

namespace ballmap {

Eigen::Matrix3Xd VolumeBasisAt::gradients() const { return jacobian.inverse().transpose() * derivatives; }

VolumeBasisAt volume_basis_at(const TensorVolume& V, const Eigen::Vector3d& uvw) {
  std::array<int, 3> span, p;
  std::array<Eigen::MatrixXd, 3> D;  // 2 by p_d+1: values and first derivatives
  for (int d = 0; d < 3; ++d) {
    p[d] = V.bases[d].degree();
    span[d] = V.bases[d].span(uvw(d));
    D[d] = V.bases[d].derivatives(span[d], uvw(d), 1);
  }
  const int nl = (p[0] + 1) * (p[1] + 1) * (p[2] + 1);
  VolumeBasisAt B;
  B.local.resize(nl);
  B.values.resize(nl);
  B.derivatives.resize(3, nl);
  B.point.setZero();
  B.jacobian.setZero();
  int a = 0;
  for (int k = 0; k <= p[2]; ++k)
    for (int j = 0; j <= p[1]; ++j)
      for (int i = 0; i <= p[0]; ++i, ++a) {
        B.local[a] = V.index(span[0] - p[0] + i, span[1] - p[1] + j, span[2] - p[2] + k);
        const double nu = D[0](0, i), nv = D[1](0, j), nw = D[2](0, k);
        B.values(a) = nu * nv * nw;
        B.derivatives.col(a) << D[0](1, i) * nv * nw, nu * D[1](1, j) * nw, nu * nv * D[2](1, k);
        const Eigen::Vector3d P = V.control.row(B.local[a]).transpose();
        B.point += B.values(a) * P;
        B.jacobian += P * B.derivatives.col(a).transpose();
      }
  return B;
}

}  // namespace ballmap
