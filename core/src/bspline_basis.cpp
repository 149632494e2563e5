// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/core/bspline_basis.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ballmap {

BSplineBasis::BSplineBasis(int degree, std::vector<double> knots) : degree_(degree), knots_(std::move(knots)) {
  const int p = degree_;
  if (p < 1) throw std::invalid_argument("B-spline basis: degree " + std::to_string(p) + " < 1");
  const int m = static_cast<int>(knots_.size());
  if (m < 2 * (p + 1))
    throw std::invalid_argument("B-spline basis: " + std::to_string(m) + " knots, an open knot vector of degree " +
                                std::to_string(p) + " needs at least " + std::to_string(2 * (p + 1)));
  for (double u : knots_)
    if (!std::isfinite(u)) throw std::invalid_argument("B-spline basis: non-finite knot");
  if (!std::is_sorted(knots_.begin(), knots_.end()))
    throw std::invalid_argument("B-spline basis: knots are not non-decreasing");
  if (!(knots_.front() < knots_.back())) throw std::invalid_argument("B-spline basis: empty parameter domain");
  for (int i = 1; i <= p; ++i)
    if (knots_[i] != knots_[0] || knots_[m - 1 - i] != knots_[m - 1])
      throw std::invalid_argument("B-spline basis: knot vector is not open (first and last " + std::to_string(p + 1) +
                                  " knots must be equal)");
  for (int i = p + 1, run = 1; i < m - p - 1; ++i) {
    run = knots_[i] == knots_[i - 1] ? run + 1 : 1;
    if (run > p)
      throw std::invalid_argument("B-spline basis: interior knot " + std::to_string(knots_[i]) + " has multiplicity > degree " +
                                  std::to_string(p));
  }
}

BSplineBasis BSplineBasis::uniform(int degree, int elements, double lo, double hi) {
  if (elements < 1) throw std::invalid_argument("B-spline basis: " + std::to_string(elements) + " elements");
  std::vector<double> U(degree + 1, lo);
  for (int e = 1; e < elements; ++e) U.push_back(lo + (hi - lo) * e / elements);
  U.insert(U.end(), degree + 1, hi);
  return BSplineBasis(degree, std::move(U));
}

std::vector<double> BSplineBasis::breakpoints() const {
  std::vector<double> b(knots_);
  b.erase(std::unique(b.begin(), b.end()), b.end());
  return b;
}

int BSplineBasis::span(double t) const {
  if (!(t >= lo() && t <= hi()))
    throw std::out_of_range("B-spline basis: parameter " + std::to_string(t) + " outside [" + std::to_string(lo()) + ", " +
                            std::to_string(hi()) + "]");
  const int n = count() - 1;
  if (t == hi()) return n;
  // The last i with u_i <= t, among p..n.
  const auto it = std::upper_bound(knots_.begin() + degree_, knots_.begin() + n + 1, t);
  return static_cast<int>(it - knots_.begin()) - 1;
}

Eigen::VectorXd BSplineBasis::values(int i, double t) const {
  const int p = degree_;
  Eigen::VectorXd N(p + 1), left(p + 1), right(p + 1);
  N(0) = 1;
  for (int j = 1; j <= p; ++j) {
    left(j) = t - knots_[i + 1 - j];
    right(j) = knots_[i + j] - t;
    double saved = 0;
    for (int r = 0; r < j; ++r) {
      const double temp = N(r) / (right(r + 1) + left(j - r));
      N(r) = saved + right(r + 1) * temp;
      saved = left(j - r) * temp;
    }
    N(j) = saved;
  }
  return N;
}

void BSplineBasis::values_and_slopes(int i, double t, double* value, double* slope) const {
  const int p = degree_;
  constexpr int kStack = 16;
  std::array<double, 3 * kStack> stack;
  std::vector<double> heap;
  double* buffer = stack.data();
  if (p + 1 > kStack) heap.resize(3 * (p + 1)), buffer = heap.data();
  double *left = buffer, *right = buffer + (p + 1), *lower = buffer + 2 * (p + 1);  // lower: the degree p-1 values
  value[0] = 1;
  for (int j = 1; j <= p; ++j) {
    left[j] = t - knots_[i + 1 - j];
    right[j] = knots_[i + j] - t;
    if (j == p)
      for (int r = 0; r < p; ++r) lower[r] = value[r];
    double saved = 0;
    for (int r = 0; r < j; ++r) {
      const double temp = value[r] / (right[r + 1] + left[j - r]);
      value[r] = saved + right[r + 1] * temp;
      saved = left[j - r] * temp;
    }
    value[j] = saved;
  }
  // N'_{i-p+r,p} = p (N_{i-p+r,p-1} / (u_{i+r} - u_{i-p+r}) - N_{i-p+r+1,p-1} / (u_{i+r+1} - u_{i-p+r+1})),
  // lower[r] = N_{i-p+1+r,p-1}.
  for (int r = 0; r <= p; ++r) {
    double d = 0;
    if (r >= 1) d += lower[r - 1] / (knots_[i + r] - knots_[i - p + r]);
    if (r <= p - 1) d -= lower[r] / (knots_[i + r + 1] - knots_[i - p + r + 1]);
    slope[r] = p * d;
  }
}

Eigen::MatrixXd BSplineBasis::derivatives(int i, double t, int k) const {
  const int p = degree_;
  Eigen::MatrixXd ndu(p + 1, p + 1), a(2, p + 1), ders = Eigen::MatrixXd::Zero(k + 1, p + 1);
  Eigen::VectorXd left(p + 1), right(p + 1);
  ndu(0, 0) = 1;
  for (int j = 1; j <= p; ++j) {
    left(j) = t - knots_[i + 1 - j];
    right(j) = knots_[i + j] - t;
    double saved = 0;
    for (int r = 0; r < j; ++r) {
      ndu(j, r) = right(r + 1) + left(j - r);  // lower triangle: knot differences
      const double temp = ndu(r, j - 1) / ndu(j, r);
      ndu(r, j) = saved + right(r + 1) * temp;  // upper triangle: basis values
      saved = left(j - r) * temp;
    }
    ndu(j, j) = saved;
  }
  for (int j = 0; j <= p; ++j) ders(0, j) = ndu(j, p);
  const int kk = std::min(k, p);
  for (int r = 0; r <= p; ++r) {
    int s1 = 0, s2 = 1;
    a(0, 0) = 1;
    for (int q = 1; q <= kk; ++q) {
      double d = 0;
      const int rq = r - q, pq = p - q;
      if (r >= q) {
        a(s2, 0) = a(s1, 0) / ndu(pq + 1, rq);
        d = a(s2, 0) * ndu(rq, pq);
      }
      const int j1 = rq >= -1 ? 1 : -rq;
      const int j2 = r - 1 <= pq ? q - 1 : p - r;
      for (int j = j1; j <= j2; ++j) {
        a(s2, j) = (a(s1, j) - a(s1, j - 1)) / ndu(pq + 1, rq + j);
        d += a(s2, j) * ndu(rq + j, pq);
      }
      if (r <= pq) {
        a(s2, q) = -a(s1, q - 1) / ndu(pq + 1, r);
        d += a(s2, q) * ndu(r, pq);
      }
      ders(q, r) = d;
      std::swap(s1, s2);
    }
  }
  double factor = p;
  for (int q = 1; q <= kk; ++q) {
    ders.row(q) *= factor;
    factor *= p - q;
  }
  return ders;
}

Eigen::VectorXd BSplineBasis::greville() const {
  Eigen::VectorXd g(count());
  for (int i = 0; i < count(); ++i) {
    double s = 0;
    for (int j = 1; j <= degree_; ++j) s += knots_[i + j];
    g(i) = s / degree_;
  }
  return g;
}

Eigen::MatrixXd BSplineBasis::insert_knot(double t, const Eigen::MatrixXd& P) {
  const int p = degree_, n = count();
  if (P.rows() != n)
    throw std::invalid_argument("knot insertion: " + std::to_string(P.rows()) + " control points for " + std::to_string(n) +
                                " basis functions");
  if (!(t > lo() && t < hi()))
    throw std::invalid_argument("knot insertion: " + std::to_string(t) + " is not inside the parameter domain");
  const int k = span(t);
  const int s = static_cast<int>(std::count(knots_.begin(), knots_.end(), t));
  if (s >= p)
    throw std::invalid_argument("knot insertion: " + std::to_string(t) + " already has multiplicity " + std::to_string(s) +
                                " >= degree " + std::to_string(p));
  Eigen::MatrixXd Q(n + 1, P.cols());
  Q.topRows(k - p + 1) = P.topRows(k - p + 1);
  Q.bottomRows(n - k + s) = P.bottomRows(n - k + s);
  for (int i = k - p + 1; i <= k - s; ++i) {
    const double alpha = (t - knots_[i]) / (knots_[i + p] - knots_[i]);
    Q.row(i) = alpha * P.row(i) + (1 - alpha) * P.row(i - 1);
  }
  knots_.insert(knots_.begin() + k + 1, t);
  return Q;
}

Eigen::RowVectorXd curve_point(const BSplineBasis& basis, const Eigen::MatrixXd& P, double t) {
  const int i = basis.span(t), p = basis.degree();
  return basis.values(i, t).transpose() * P.middleRows(i - p, p + 1);
}

std::vector<double> sample_parameters(const BSplineBasis& basis, int samples_per_element) {
  if (samples_per_element < 1) throw std::invalid_argument("samples_per_element must be >= 1");
  const std::vector<double> breaks = basis.breakpoints();
  std::vector<double> t{breaks.front()};
  for (size_t e = 0; e + 1 < breaks.size(); ++e) {
    for (int s = 1; s < samples_per_element; ++s)
      t.push_back(breaks[e] + (breaks[e + 1] - breaks[e]) * s / samples_per_element);
    t.push_back(breaks[e + 1]);
  }
  return t;
}

}  // namespace ballmap
