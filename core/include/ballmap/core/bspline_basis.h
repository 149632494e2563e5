// SPDX-License-Identifier: GPL-3.0-or-later
// Univariate B-spline basis on an open (clamped) knot vector: span search, Cox–de Boor values
// and derivatives (The NURBS Book A2.1–A2.3), Greville abscissae and Boehm knot insertion.
#pragma once

#include <vector>

#include <Eigen/Core>

namespace ballmap {

// The B-spline basis of degree p on an open knot vector U = (u_0, ..., u_m): the first and last
// p+1 knots are equal, the others non-decreasing with multiplicity at most p, so the basis is C0
// at least. It has count() = m - p functions N_0..N_{n} (n = count()-1) on [U.front(), U.back()].
class BSplineBasis {
 public:
  // Throws std::invalid_argument if degree < 1, or U is not open, non-decreasing and with
  // interior multiplicities <= degree, or the domain is empty.
  BSplineBasis(int degree, std::vector<double> knots);

  // The open uniform knot vector of `elements` equal elements on [lo, hi]; elements >= 1.
  static BSplineBasis uniform(int degree, int elements, double lo = 0, double hi = 1);

  int degree() const { return degree_; }
  const std::vector<double>& knots() const { return knots_; }
  int count() const { return static_cast<int>(knots_.size()) - degree_ - 1; }
  double lo() const { return knots_.front(); }
  double hi() const { return knots_.back(); }
  // The distinct knots, lo to hi: the element boundaries.
  std::vector<double> breakpoints() const;

  // The span index i with u_i <= t < u_{i+1}, p <= i <= n (t = hi gives the last non-empty
  // span). Throws std::out_of_range if t is outside [lo, hi] (or NaN).
  int span(double t) const;

  // The p+1 values N_{i-p..i}(t) for i = span(t) (A2.2).
  Eigen::VectorXd values(int span, double t) const;
  // (k+1) by (p+1): row j holds the j-th derivatives of N_{i-p..i} at t; rows j > p are zero (A2.3).
  Eigen::MatrixXd derivatives(int span, double t, int k) const;
  // The values and first derivatives of N_{i-p..i} at t into value[0..p] and slope[0..p] (A2.2,
  // then eq. 2.9 on the degree p-1 values), without allocating up to degree 15: for the hot loops.
  void values_and_slopes(int span, double t, double* value, double* slope) const;

  // Greville abscissae ξ*_i = (u_{i+1} + ... + u_{i+p}) / p: the coefficients of the identity.
  Eigen::VectorXd greville() const;

  // Inserts t (lo < t < hi, current multiplicity < p) once by Boehm's algorithm and returns the
  // new control polygon: P has count() rows of any dimension, the result count()+1 rows. The curve
  // Σ N_i(t) P_i is unchanged. Throws std::invalid_argument on a bad t or row count.
  Eigen::MatrixXd insert_knot(double t, const Eigen::MatrixXd& P);

 private:
  int degree_;
  std::vector<double> knots_;
};

// The sample parameters of one direction: every breakpoint and `samples_per_element` - 1 evenly
// spaced values inside each knot span, increasing from lo to hi. Throws std::invalid_argument
// if samples_per_element < 1.
std::vector<double> sample_parameters(const BSplineBasis& basis, int samples_per_element);

// Σ_i N_i(t) P_i for the control polygon P (basis.count() rows).
Eigen::RowVectorXd curve_point(const BSplineBasis& basis, const Eigen::MatrixXd& P, double t);

}  // namespace ballmap
