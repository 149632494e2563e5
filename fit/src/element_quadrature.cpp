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

namespace {

// Σ_a C_a N_a and its three parametric derivatives at every node of element e for the nl by m
// coefficients C (row a = i + (p_u+1)(j + (p_v+1)k)): contracted one direction at a time. Outputs
// are nq by m (node q = qa + n_u(qb + n_v qc)).
void contract(const VolumeQuadrature& Q, const std::array<int, 3>& e, const Eigen::MatrixXd& C, Eigen::MatrixXd& value,
              std::array<Eigen::MatrixXd, 3>& derivative) {
  const auto& [Qu, Qv, Qw] = Q.directions;
  const int nu = Qu.degree + 1, nv = Qv.degree + 1, nw = Qw.degree + 1;  // functions per direction
  const int mu = Qu.points, mv = Qv.points, mw = Qw.points;              // nodes per direction
  const int m = static_cast<int>(C.cols());
  const double* Nu = &Qu.values[e[0] * mu * nu];
  const double* Du = &Qu.derivatives[e[0] * mu * nu];
  const double* Nv = &Qv.values[e[1] * mv * nv];
  const double* Dv = &Qv.derivatives[e[1] * mv * nv];
  const double* Nw = &Qw.values[e[2] * mw * nw];
  const double* Dw = &Qw.derivatives[e[2] * mw * nw];
  // Over u: A0 = Σ_i N_i C, A1 = Σ_i N'_i C, rows qa + mu(j + nv k).
  Eigen::MatrixXd A0 = Eigen::MatrixXd::Zero(mu * nv * nw, m), A1 = Eigen::MatrixXd::Zero(mu * nv * nw, m);
  for (int jk = 0; jk < nv * nw; ++jk)
    for (int qa = 0; qa < mu; ++qa)
      for (int i = 0; i < nu; ++i) {
        A0.row(qa + mu * jk) += Nu[qa * nu + i] * C.row(i + nu * jk);
        A1.row(qa + mu * jk) += Du[qa * nu + i] * C.row(i + nu * jk);
      }
  // Over v: B00 = Σ_j N_j A0, B10 = Σ_j N_j A1, B01 = Σ_j N'_j A0, rows qa + mu(qb + mv k).
  Eigen::MatrixXd B00 = Eigen::MatrixXd::Zero(mu * mv * nw, m), B10 = B00, B01 = B00;
  for (int k = 0; k < nw; ++k)
    for (int qb = 0; qb < mv; ++qb)
      for (int j = 0; j < nv; ++j) {
        const double n = Nv[qb * nv + j], d = Dv[qb * nv + j];
        for (int qa = 0; qa < mu; ++qa) {
          const int to = qa + mu * (qb + mv * k), from = qa + mu * (j + nv * k);
          B00.row(to) += n * A0.row(from);
          B10.row(to) += n * A1.row(from);
          B01.row(to) += d * A0.row(from);
        }
      }
  // Over w.
  value.setZero(mu * mv * mw, m);
  for (auto& D : derivative) D.setZero(mu * mv * mw, m);
  for (int qc = 0; qc < mw; ++qc)
    for (int k = 0; k < nw; ++k) {
      const double n = Nw[qc * nw + k], d = Dw[qc * nw + k];
      for (int ab = 0; ab < mu * mv; ++ab) {
        const int to = ab + mu * mv * qc, from = ab + mu * mv * k;
        value.row(to) += n * B00.row(from);
        derivative[0].row(to) += n * B10.row(from);
        derivative[1].row(to) += n * B01.row(from);
        derivative[2].row(to) += d * B00.row(from);
      }
    }
}

}  // namespace

void element_geometry(const TensorVolume& V, const VolumeQuadrature& Q, const std::array<int, 3>& e, ElementGeometry& out) {
  const auto& [Qu, Qv, Qw] = Q.directions;
  const int p0 = Qu.degree, p1 = Qv.degree, p2 = Qw.degree;
  const int nl = (p0 + 1) * (p1 + 1) * (p2 + 1), nq = Qu.points * Qv.points * Qw.points;
  out.local.resize(nl);
  Eigen::MatrixXd X(nl, 3);  // the element's control points
  int a = 0;
  for (int k = 0; k <= p2; ++k)
    for (int j = 0; j <= p1; ++j)
      for (int i = 0; i <= p0; ++i, ++a) {
        out.local[a] = V.index(Qu.span[e[0]] - p0 + i, Qv.span[e[1]] - p1 + j, Qw.span[e[2]] - p2 + k);
        X.row(a) = V.control.row(out.local[a]);
      }
  Eigen::MatrixXd x;
  std::array<Eigen::MatrixXd, 3> dx;  // nq by 3: ∂x/∂(direction d) at the nodes
  contract(Q, e, X, x, dx);
  out.points = x.transpose();
  out.dx.resize(nq);
  out.inverse_jacobians.resize(nq);
  int q = 0;
  for (int qc = 0; qc < Qw.points; ++qc)
    for (int qb = 0; qb < Qv.points; ++qb)
      for (int qa = 0; qa < Qu.points; ++qa, ++q) {
        Eigen::Matrix3d J;  // column d: ∂x/∂(direction d)
        for (int d = 0; d < 3; ++d) J.col(d) = dx[d].row(q).transpose();
        out.dx(q) = Qu.weights[e[0] * Qu.points + qa] * Qv.weights[e[1] * Qv.points + qb] * Qw.weights[e[2] * Qw.points + qc] *
                    std::abs(J.determinant());
        out.inverse_jacobians[q] = J.inverse();
      }
}

void element_field(const VolumeQuadrature& Q, const std::array<int, 3>& e, const ElementGeometry& g, const Eigen::VectorXd& c,
                   Eigen::VectorXd& values, Eigen::Matrix3Xd& gradients) {
  Eigen::MatrixXd u;
  std::array<Eigen::MatrixXd, 3> du;  // nq by 1: ∂u/∂(direction d)
  contract(Q, e, c, u, du);
  values = u.col(0);
  gradients.resize(3, u.rows());
  for (int q = 0; q < u.rows(); ++q)
    gradients.col(q) = g.inverse_jacobians[q].transpose() * Eigen::Vector3d(du[0](q, 0), du[1](q, 0), du[2](q, 0));
}

void element_points(const TensorVolume& V, const VolumeQuadrature& Q, const std::array<int, 3>& e, ElementPoints& out) {
  element_geometry(V, Q, e, out);
  const auto& [Qu, Qv, Qw] = Q.directions;
  const int p0 = Qu.degree, p1 = Qv.degree, p2 = Qw.degree;
  const int nl = (p0 + 1) * (p1 + 1) * (p2 + 1), nq = Qu.points * Qv.points * Qw.points;
  out.values.resize(nl, nq);
  out.gradients.resize(3 * nq, nl);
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
        int a = 0;
        for (int k = 0; k <= p2; ++k)
          for (int j = 0; j <= p1; ++j) {
            const double vw = nv[j] * nw[k], dvw = dv[j] * nw[k], vdw = nv[j] * dw[k];
            for (int i = 0; i <= p0; ++i, ++a) {
              out.values(a, q) = nu[i] * vw;
              D(0, a) = du[i] * vw;
              D(1, a) = nu[i] * dvw;
              D(2, a) = nu[i] * vdw;
            }
          }
        // Coefficient-based product: the inner size 3 is too small for blocked GEMM to pay off.
        out.gradients.middleRows<3>(3 * q).noalias() = out.inverse_jacobians[q].transpose().lazyProduct(D);
      }
}

}  // namespace ballmap
