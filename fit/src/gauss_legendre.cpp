// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/fit/gauss_legendre.h"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>

namespace ballmap {

void gauss_legendre(int n, double lo, double hi, Eigen::VectorXd& nodes, Eigen::VectorXd& weights) {
  if (n < 1) throw std::invalid_argument("Gauss-Legendre: " + std::to_string(n) + " points");
  nodes.resize(n);
  weights.resize(n);
  // P_n(x) and P_n'(x) by the three-term recurrence.
  const auto legendre = [n](double x) {
    double p0 = 1, p1 = x;
    for (int k = 2; k <= n; ++k) {
      const double p2 = ((2 * k - 1) * x * p1 - (k - 1) * p0) / k;
      p0 = p1;
      p1 = p2;
    }
    return std::pair<double, double>{p1, n * (x * p1 - p0) / (x * x - 1)};
  };
  // Newton's method from Chebyshev-like guesses; the roots are symmetric about 0.
  const double h = 0.5 * (hi - lo), c = 0.5 * (hi + lo);
  for (int i = 0; i < (n + 1) / 2; ++i) {
    double x = std::cos(std::numbers::pi * (i + 0.75) / (n + 0.5));
    for (int it = 0; it < 100; ++it) {
      const auto [p, dp] = legendre(x);
      const double dx = p / dp;
      x -= dx;
      if (std::abs(dx) < 1e-16) break;
    }
    const double dp = legendre(x).second;
    nodes(i) = c - h * x;
    nodes(n - 1 - i) = c + h * x;
    weights(i) = weights(n - 1 - i) = h * 2 / ((1 - x * x) * dp * dp);
  }
  if (n % 2 == 1) nodes(n / 2) = 0.5 * (lo + hi);
}

namespace {

// All Gauss nodes x and weights w of n points per element, per direction, ascending.
void gauss_grid(const TensorVolume& V, int n, std::array<std::vector<double>, 3>& x, std::array<std::vector<double>, 3>& w) {
  for (int d = 0; d < 3; ++d) {
    const auto b = V.bases[d].breakpoints();
    for (size_t e = 0; e + 1 < b.size(); ++e) {
      Eigen::VectorXd gx, gw;
      gauss_legendre(n, b[e], b[e + 1], gx, gw);
      x[d].insert(x[d].end(), gx.begin(), gx.end());
      w[d].insert(w[d].end(), gw.begin(), gw.end());
    }
  }
}

}  // namespace

void for_each_gauss_jacobian(const TensorVolume& V, int n,
                             const std::function<void(const Eigen::Vector3d&, const Eigen::Matrix3d&, double)>& f) {
  std::array<std::vector<double>, 3> x, w;
  gauss_grid(V, n, x, w);
  V.for_each_grid_jacobian(x, [&](int i, int j, int k, const Eigen::Matrix3d& J) {
    f({x[0][i], x[1][j], x[2][k]}, J, w[0][i] * w[1][j] * w[2][k]);
  });
}

void for_each_gauss_point(const TensorVolume& V, int n, const std::function<void(const Eigen::Vector3d&, double)>& f) {
  std::array<std::vector<double>, 3> x, w;  // all Gauss nodes and weights per direction
  gauss_grid(V, n, x, w);
  for (size_t k = 0; k < x[2].size(); ++k)
    for (size_t j = 0; j < x[1].size(); ++j)
      for (size_t i = 0; i < x[0].size(); ++i) f({x[0][i], x[1][j], x[2][k]}, w[0][i] * w[1][j] * w[2][k]);
}

}  // namespace ballmap
