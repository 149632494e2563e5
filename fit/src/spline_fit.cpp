// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/fit/spline_fit.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/CholmodSupport>

#include "ballmap/fit/ball_locator.h"
#include "ballmap/fit/cubed_sphere.h"
#include "ballmap/fit/gauss_legendre.h"
#include "ballmap/fit/multipatch_dofs.h"

namespace ballmap {

namespace {

// The 1D Gauss-quadrature Gram matrices of a basis with q points per element: values (M), first (G)
// and second (K) derivatives, M_ij = Σ_g w_g N_i(t_g) N_j(t_g) etc., and the same with each
// element weighted by (its length / span)^(4/3) (Ms, Gs, Ks; span 0: weight 1), so that the
// product of the three directions' weights is (h/span)⁴ on an element of edge h.
struct Gram1D {
  Eigen::MatrixXd M, G, K, Ms, Gs, Ks;
  // Per element (knot span of nonzero length): the index of its first function and its (p+1)²
  // blocks of Ms, Gs and Ks.
  std::vector<int> first;
  std::vector<Eigen::MatrixXd> element_Ms, element_Gs, element_Ks;
};
Gram1D gram_matrices(const BSplineBasis& basis, int q, double span_length) {
  const int n = basis.count(), p = basis.degree();
  const Eigen::MatrixXd zero = Eigen::MatrixXd::Zero(n, n);
  const Eigen::MatrixXd block = Eigen::MatrixXd::Zero(p + 1, p + 1);
  Gram1D g{zero, zero, zero, zero, zero, zero, {}, {}, {}, {}};
  const auto b = basis.breakpoints();
  for (size_t e = 0; e + 1 < b.size(); ++e) {
    const double scale = span_length > 0 ? std::pow((b[e + 1] - b[e]) / span_length, 4.0 / 3.0) : 1.0;
    Eigen::VectorXd t, w;
    gauss_legendre(q, b[e], b[e + 1], t, w);
    g.first.push_back(basis.span(0.5 * (b[e] + b[e + 1])) - p);
    g.element_Ms.push_back(block), g.element_Gs.push_back(block), g.element_Ks.push_back(block);
    for (int s = 0; s < q; ++s) {
      const int span = basis.span(t(s));
      const Eigen::MatrixXd D = basis.derivatives(span, t(s), 2);
      for (int i = 0; i <= p; ++i)
        for (int j = 0; j <= p; ++j) {
          const int r = span - p + i, c = span - p + j;
          g.M(r, c) += w(s) * D(0, i) * D(0, j);
          g.G(r, c) += w(s) * D(1, i) * D(1, j);
          g.K(r, c) += w(s) * D(2, i) * D(2, j);
          g.Ms(r, c) += scale * w(s) * D(0, i) * D(0, j);
          g.Gs(r, c) += scale * w(s) * D(1, i) * D(1, j);
          g.Ks(r, c) += scale * w(s) * D(2, i) * D(2, j);
          g.element_Ms.back()(i, j) += scale * w(s) * D(0, i) * D(0, j);
          g.element_Gs.back()(i, j) += scale * w(s) * D(1, i) * D(1, j);
          g.element_Ks.back()(i, j) += scale * w(s) * D(2, i) * D(2, j);
        }
    }
  }
  return g;
}

// The entry of ∫|D²x|² for one pair of tensor-product functions from the 1D Gram entries of
// their directions: values (M), first (G) and second (K) derivatives.
double curvature_entry(double Mu, double Mv, double Mw, double Gu, double Gv, double Gw, double Ku, double Kv, double Kw) {
  return Ku * Mv * Mw + Mu * Kv * Mw + Mu * Mv * Kw + 2 * (Gu * Gv * Mw + Gu * Mv * Gw + Mu * Gv * Gw);
}

}  // namespace

Eigen::Vector3d ball_layout_map(BallLayout layout, int patch, const Eigen::Vector3d& uvw) {
  return layout == BallLayout::seven ? cubed_sphere_map(patch, uvw) : single_patch_ball_map(uvw);
}

Multipatch ball_layout(BallLayout layout, int degree, int elements) {
  return layout == BallLayout::seven ? cubed_sphere_ball(degree, elements) : single_patch_ball(degree, elements);
}

void fit_sample_points(const Multipatch& net, int q, Eigen::VectorXi& patch, RowMatrixX3d& uvw, Eigen::VectorXd& weight) {
  std::vector<int> ps;
  std::vector<Eigen::Vector3d> xs;
  std::vector<double> ws;
  for (int k = 0; k < static_cast<int>(net.patches.size()); ++k)
    for_each_gauss_point(net.patches[k], q, [&](const Eigen::Vector3d& x, double w) {
      ps.push_back(k);
      xs.push_back(x);
      ws.push_back(w);
    });
  const int n = static_cast<int>(ps.size());
  patch = Eigen::Map<Eigen::VectorXi>(ps.data(), n);
  weight = Eigen::Map<Eigen::VectorXd>(ws.data(), n);
  uvw.resize(n, 3);
  for (int s = 0; s < n; ++s) uvw.row(s) = xs[s].transpose();
}

Multipatch fit_least_squares(const Multipatch& net, int q, const RowMatrixX3d& Y, double smoothing, Eigen::VectorXd* residuals,
                             double smoothing_span, const ElementFactors& element_smoothing) {
  if (!element_smoothing.empty() && element_smoothing.size() != net.patches.size())
    throw std::invalid_argument("spline fit: element smoothing factors for " + std::to_string(element_smoothing.size()) +
                                " patches of " + std::to_string(net.patches.size()));
  for (const TensorVolume& V : net.patches)
    for (const BSplineBasis& b : V.bases)
      if (q < b.degree() + 1)
        throw std::invalid_argument("spline fit: " + std::to_string(q) + " samples per element direction for degree " +
                                    std::to_string(b.degree()) + " (need >= degree + 1)");
  if (!(smoothing >= 0)) throw std::invalid_argument("spline fit: smoothing weight " + std::to_string(smoothing) + " < 0");
  Eigen::VectorXi patch;
  RowMatrixX3d uvw;
  Eigen::VectorXd weight;
  fit_sample_points(net, q, patch, uvw, weight);
  if (Y.rows() != patch.size())
    throw std::invalid_argument("spline fit: " + std::to_string(Y.rows()) + " sample values for " +
                                std::to_string(patch.size()) + " sample points");

  const MultipatchDofs dofs = number_dofs(net);
  const int unknowns = dofs.count;
  const std::vector<std::vector<int>>& numbering = dofs.global;
  std::vector<Eigen::Triplet<double>> triplets;
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(unknowns, 3);
  for (size_t k = 0; k < net.patches.size(); ++k) {
    const TensorVolume& V = net.patches[k];
    const std::array<Gram1D, 3> g{gram_matrices(V.bases[0], q, smoothing_span), gram_matrices(V.bases[1], q, smoothing_span),
                                  gram_matrices(V.bases[2], q, smoothing_span)};
    const std::array<int, 3> p{V.bases[0].degree(), V.bases[1].degree(), V.bases[2].degree()};
    // Σ_s w_s N_r N_r' is M⊗M⊗M on the tensor Gauss grid; ∫|D²x|² is the sum over the Hessian's
    // entries of the Kronecker products with K (∂²) or G (∂ twice, off-diagonal entries twice).
    for (int k0 = 0; k0 < V.count(2); ++k0)
      for (int j0 = 0; j0 < V.count(1); ++j0)
        for (int i0 = 0; i0 < V.count(0); ++i0)
          for (int k1 = std::max(0, k0 - p[2]); k1 <= std::min(V.count(2) - 1, k0 + p[2]); ++k1)
            for (int j1 = std::max(0, j0 - p[1]); j1 <= std::min(V.count(1) - 1, j0 + p[1]); ++j1)
              for (int i1 = std::max(0, i0 - p[0]); i1 <= std::min(V.count(0) - 1, i0 + p[0]); ++i1) {
                const double Mu = g[0].Ms(i0, i1), Mv = g[1].Ms(j0, j1), Mw = g[2].Ms(k0, k1);
                const double Gu = g[0].Gs(i0, i1), Gv = g[1].Gs(j0, j1), Gw = g[2].Gs(k0, k1);
                const double hessian =
                    curvature_entry(Mu, Mv, Mw, Gu, Gv, Gw, g[0].Ks(i0, i1), g[1].Ks(j0, j1), g[2].Ks(k0, k1));
                const double data = g[0].M(i0, i1) * g[1].M(j0, j1) * g[2].M(k0, k1);
                const int row = numbering[k][V.index(i0, j0, k0)], col = numbering[k][V.index(i1, j1, k1)];
                if (row >= col) triplets.emplace_back(row, col, data + smoothing * hessian);
              }
    // The extra penalty (factor - 1) λ ∫_e |D²x|² of the elements with a factor > 1, element by element.
    if (element_smoothing.empty()) continue;
    const int ne0 = static_cast<int>(g[0].first.size()), ne1 = static_cast<int>(g[1].first.size()),
              ne2 = static_cast<int>(g[2].first.size());
    if (static_cast<int>(element_smoothing[k].size()) != ne0 * ne1 * ne2)
      throw std::invalid_argument("spline fit: " + std::to_string(element_smoothing[k].size()) +
                                  " element smoothing factors for the " + std::to_string(ne0 * ne1 * ne2) +
                                  " elements of patch " + std::to_string(k));
    for (int ek = 0; ek < ne2; ++ek)
      for (int ej = 0; ej < ne1; ++ej)
        for (int ei = 0; ei < ne0; ++ei) {
          const double factor = element_smoothing[k][ei + ne0 * (ej + ne1 * ek)];
          if (!(factor >= 1)) throw std::invalid_argument("spline fit: element smoothing factor < 1");
          if (factor == 1) continue;
          const double extra = (factor - 1) * smoothing;
          const Eigen::MatrixXd &Mu = g[0].element_Ms[ei], &Mv = g[1].element_Ms[ej], &Mw = g[2].element_Ms[ek];
          const Eigen::MatrixXd &Gu = g[0].element_Gs[ei], &Gv = g[1].element_Gs[ej], &Gw = g[2].element_Gs[ek];
          const Eigen::MatrixXd &Ku = g[0].element_Ks[ei], &Kv = g[1].element_Ks[ej], &Kw = g[2].element_Ks[ek];
          for (int c0 = 0; c0 <= p[2]; ++c0)
            for (int b0 = 0; b0 <= p[1]; ++b0)
              for (int a0 = 0; a0 <= p[0]; ++a0) {
                const int row = numbering[k][V.index(g[0].first[ei] + a0, g[1].first[ej] + b0, g[2].first[ek] + c0)];
                for (int c1 = 0; c1 <= p[2]; ++c1)
                  for (int b1 = 0; b1 <= p[1]; ++b1)
                    for (int a1 = 0; a1 <= p[0]; ++a1) {
                      const int col = numbering[k][V.index(g[0].first[ei] + a1, g[1].first[ej] + b1, g[2].first[ek] + c1)];
                      if (row < col) continue;
                      triplets.emplace_back(row, col,
                                            extra * curvature_entry(Mu(a0, a1), Mv(b0, b1), Mw(c0, c1), Gu(a0, a1), Gv(b0, b1),
                                                                    Gw(c0, c1), Ku(a0, a1), Kv(b0, b1), Kw(c0, c1)));
                    }
              }
        }
  }
  for (int s = 0; s < patch.size(); ++s) {
    const TensorVolume& V = net.patches[patch(s)];
    std::array<int, 3> span;
    std::array<Eigen::VectorXd, 3> N;
    for (int d = 0; d < 3; ++d) {
      span[d] = V.bases[d].span(uvw(s, d));
      N[d] = V.bases[d].values(span[d], uvw(s, d));
    }
    for (int c = 0; c < N[2].size(); ++c)
      for (int b = 0; b < N[1].size(); ++b)
        for (int a = 0; a < N[0].size(); ++a) {
          const int r = V.index(span[0] - V.bases[0].degree() + a, span[1] - V.bases[1].degree() + b,
                                span[2] - V.bases[2].degree() + c);
          rhs.row(numbering[patch(s)][r]) += weight(s) * N[0](a) * N[1](b) * N[2](c) * Y.row(s);
        }
  }
  Eigen::SparseMatrix<double> A(unknowns, unknowns);
  A.setFromTriplets(triplets.begin(), triplets.end());
  Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>, Eigen::Lower> cholesky;
  cholesky.cholmod().print = 0;  // failures are reported by the exception below, not on stderr
  cholesky.compute(A);  // the lower triangle
  if (cholesky.info() != Eigen::Success) throw std::runtime_error("spline fit: normal equations not positive definite");
  const Eigen::MatrixXd X = cholesky.solve(rhs);

  Multipatch fit = net;
  for (size_t k = 0; k < fit.patches.size(); ++k)
    for (int r = 0; r < fit.patches[k].control.rows(); ++r) fit.patches[k].control.row(r) = X.row(numbering[k][r]);
  if (residuals) {
    residuals->resize(patch.size());
    for (int s = 0; s < patch.size(); ++s)
      (*residuals)(s) = (fit.patches[patch(s)].point(uvw.row(s).transpose()) - Y.row(s).transpose()).norm();
  }
  return fit;
}

RowMatrixX3d inverse_map_at(const BallLocator& ball, const RowMatrixX3d& source, const RowMatrixX3d& X, long* in_gap) {
  std::vector<char> gap;
  const BallLocation loc = ball.locate(ball.pull_onto_polyhedron(X, &gap));
  if (in_gap) *in_gap = std::count(gap.begin(), gap.end(), 1);
  return barycentric_interpolate(ball.mesh().T, loc, source);
}

RowMatrixX3d inverse_map_at(const TetMesh& ball, const RowMatrixX3d& source, const RowMatrixX3d& X, long* in_gap) {
  return inverse_map_at(BallLocator(ball), source, X, in_gap);
}

Multipatch fit_inverse_map(const TetMesh& ball, const RowMatrixX3d& source, const FitOptions& options, FitStats* stats) {
  return fit_inverse_map(ball, source, ball_layout(options.layout, options.degree, options.elements), options, stats);
}

Multipatch fit_inverse_map(const TetMesh& ball, const RowMatrixX3d& source, const Multipatch& net, const FitOptions& options,
                           FitStats* stats, const ElementFactors& element_smoothing) {
  const auto start = std::chrono::steady_clock::now();
  if (source.rows() != ball.V.rows())
    throw std::invalid_argument("spline fit: " + std::to_string(source.rows()) + " source positions for " +
                                std::to_string(ball.V.rows()) + " ball vertices");
  int degree = 0;
  for (const TensorVolume& V : net.patches)
    for (const BSplineBasis& b : V.bases) degree = std::max(degree, b.degree());
  const int q = options.samples > 0 ? options.samples : degree + 1;
  Eigen::VectorXi patch;
  RowMatrixX3d uvw;
  Eigen::VectorXd weight;
  fit_sample_points(net, q, patch, uvw, weight);
  RowMatrixX3d X(patch.size(), 3);
  for (int s = 0; s < patch.size(); ++s) X.row(s) = ball_layout_map(options.layout, patch(s), uvw.row(s).transpose());
  long in_gap = 0;
  const RowMatrixX3d Y = inverse_map_at(ball, source, X, &in_gap);
  Eigen::VectorXd residuals;
  Multipatch fit = fit_least_squares(net, q, Y, options.smoothing, &residuals,
                                     options.smoothing_span > 0 ? options.smoothing_span : 1.0 / options.elements, element_smoothing);
  if (stats) {
    const double diagonal = (source.colwise().maxCoeff() - source.colwise().minCoeff()).norm();
    stats->samples = patch.size();
    stats->outside = in_gap;
    stats->control_points = number_dofs(net).count;
    stats->rms_residual_rel = std::sqrt(residuals.squaredNorm() / residuals.size()) / diagonal;
    stats->max_residual_rel = residuals.maxCoeff() / diagonal;
    stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return fit;
}

}  // namespace ballmap
