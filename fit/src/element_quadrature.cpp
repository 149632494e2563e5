// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/fit/element_quadrature.h"

#include <cmath>

#include <Eigen/LU>

#include "ballmap/fit/gauss_legendre.h"

namespace ballmap {

VolumeQuadrature::VolumeQuadrature(const TensorVolume& V, const std::array<int, 3>& points) {
  for (int d = 0; d < 3; ++d) {
    Direction& D = directions[d];
    const BSplineBasis& b = V.bases[d];
    D.degree = b.degree();
    D.points = points[d];
    const std::vector<double> breaks = b.breakpoints();
    for (size_t e = 0; e + 1 < breaks.size(); ++e) {
      Eigen::VectorXd x, w;
      gauss_legendre(D.points, breaks[e], breaks[e + 1], x, w);
      const int span = b.span(x(0));  // Gauss nodes are interior: every node of e has this span
      D.span.push_back(span);
      for (int q = 0; q < D.points; ++q) {
        D.weights.push_back(w(q));
        const Eigen::MatrixXd N = b.derivatives(span, x(q), 1);
        for (int i = 0; i <= D.degree; ++i) {
          D.values.push_back(N(0, i));
          D.derivatives.push_back(N(1, i));
        }
      }
    }
  }
}

void element_points(const TensorVolume& V, const VolumeQuadrature& Q, const std::array<int, 3>& e, ElementPoints& out) {
  const auto& [Qu, Qv, Qw] = Q.directions;
  const int p0 = Qu.degree, p1 = Qv.degree, p2 = Qw.degree;
  const int nl = (p0 + 1) * (p1 + 1) * (p2 + 1), nq = Qu.points * Qv.points * Qw.points;
  out.local.resize(nl);
  out.dx.resize(nq);
  out.points.resize(3, nq);
  out.values.resize(nl, nq);
  out.gradients.resize(3 * nq, nl);
  Eigen::Matrix<double, Eigen::Dynamic, 3> X(nl, 3);  // the element's control points
  int a = 0;
  for (int k = 0; k <= p2; ++k)
    for (int j = 0; j <= p1; ++j)
      for (int i = 0; i <= p0; ++i, ++a) {
        out.local[a] = V.index(Qu.span[e[0]] - p0 + i, Qv.span[e[1]] - p1 + j, Qw.span[e[2]] - p2 + k);
        X.row(a) = V.control.row(out.local[a]);
      }
  Eigen::Matrix3Xd D(3, nl);  // ∂N_a/∂(u,v,w) at one node
  int q = 0;
  for (int qc = 0; qc < Qw.points; ++qc)
    for (int qb = 0; qb < Qv.points; ++qb)
      for (int qa = 0; qa < Qu.points; ++qa, ++q) {
        const double* nu = &Qu.values[(e[0] * Qu.points + qa) * (p0 + 1)];
        const double* du = &Qu.derivatives[(e[0] * Qu.points + qa) * (p0 + 1)];
        const double* nv = &Qv.values[(e[1] * Qv.points + qb) * (p1 + 1)];
        const double* dv = &Qv.derivatives[(e[1] * Qv.points + qb) * (p1 + 1)];
        const double* nw = &Qw.values[(e[2] * Qw.points + qc) * (p2 + 1)];
        const double* dw = &Qw.derivatives[(e[2] * Qw.points + qc) * (p2 + 1)];
        a = 0;
        for (int k = 0; k <= p2; ++k)
          for (int j = 0; j <= p1; ++j)
            for (int i = 0; i <= p0; ++i, ++a) {
              out.values(a, q) = nu[i] * nv[j] * nw[k];
              D(0, a) = du[i] * nv[j] * nw[k];
              D(1, a) = nu[i] * dv[j] * nw[k];
              D(2, a) = nu[i] * nv[j] * dw[k];
            }
        // Coefficient-based products: the inner size nl is too small for blocked GEMM to pay off.
        const Eigen::Matrix3d J = D.lazyProduct(X).transpose();  // column d: ∂x/∂(direction d)
        out.points.col(q) = X.transpose().lazyProduct(out.values.col(q));
        out.dx(q) = Qu.weights[e[0] * Qu.points + qa] * Qv.weights[e[1] * Qv.points + qb] * Qw.weights[e[2] * Qw.points + qc] *
                    std::abs(J.determinant());
        out.gradients.middleRows<3>(3 * q).noalias() = J.inverse().transpose().lazyProduct(D);
      }
}

}  // namespace ballmap
