// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/fit/jacobian_certificate.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <vector>

#include <Eigen/LU>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace ballmap {

namespace {

// The Chebyshev–Lobatto nodes of degree q on [0, 1] and the inverse of the Bernstein–Vandermonde
// matrix there, V_ij = B_j^q(t_i): b = V⁻¹ v are the Bernstein coefficients of the values v.
struct BernsteinTransform {
  std::vector<double> t;
  Eigen::MatrixXd inverse;
  double inverse_norm = 0;  // ‖V⁻¹‖∞
  explicit BernsteinTransform(int q) {
    Eigen::MatrixXd V(q + 1, q + 1);
    for (int i = 0; i <= q; ++i) {
      t.push_back(0.5 * (1 - std::cos(M_PI * i / q)));
      double binomial = 1;
      for (int j = 0; j <= q; ++j) {
        V(i, j) = binomial * std::pow(t[i], j) * std::pow(1 - t[i], q - j);
        binomial = binomial * (q - j) / (j + 1);
      }
    }
    inverse = V.inverse();
    inverse_norm = inverse.cwiseAbs().rowwise().sum().maxCoeff();
  }
};

// Boxes examined per element at most (depth first): where det J touches 0 between the nodes the
// uncertain boxes multiply with depth, and the element stays uncertain at a bounded cost.
constexpr int kMaxBoxesPerElement = 512;

struct Box {
  std::array<double, 3> lo, hi;
  int depth;
  double parent_bound = std::numeric_limits<double>::infinity();  // the bound of the box it was split from
};

// The outcome of one element: 1 certified, -1 negative, 0 uncertain; its bound and smallest node value.
struct ElementResult {
  int state = 1;
  double bound = std::numeric_limits<double>::infinity(), min_det = std::numeric_limits<double>::infinity();
  Eigen::Vector3d min_uvw = Eigen::Vector3d::Zero();
};

ElementResult certify_element(const TensorVolume& V, const std::array<const BernsteinTransform*, 3>& T, Box element,
                              int max_depth) {
  const int n0 = static_cast<int>(T[0]->t.size()), n1 = static_cast<int>(T[1]->t.size()), n2 = static_cast<int>(T[2]->t.size());
  const int strides[3] = {1, n0, n0 * n1};
  const double tolerance = 1e-12 * T[0]->inverse_norm * T[1]->inverse_norm * T[2]->inverse_norm;
  ElementResult r;
  std::vector<Box> boxes{element};
  std::vector<double> c(static_cast<size_t>(n0) * n1 * n2), next(c.size());
  for (int examined = 0; !boxes.empty(); ++examined) {
    if (examined == kMaxBoxesPerElement) {  // the boxes left are neither proved nor refuted
      for (const Box& left : boxes) r.bound = std::min(r.bound, left.parent_bound);
      r.state = 0;
      return r;
    }
    const Box B = boxes.back();
    boxes.pop_back();
    double hadamard = 0;
    bool folded = false;
    for (int k = 0; k < n2; ++k)
      for (int j = 0; j < n1; ++j)
        for (int i = 0; i < n0; ++i) {
          const int index[3] = {i, j, k};
          Eigen::Vector3d uvw;
          for (int d = 0; d < 3; ++d) uvw(d) = B.lo[d] + (B.hi[d] - B.lo[d]) * T[d]->t[index[d]];
          const Eigen::Matrix3d J = V.jacobian(uvw);
          const double det = J.determinant();
          c[i + n0 * (j + n1 * k)] = det;
          hadamard = std::max(hadamard, J.col(0).norm() * J.col(1).norm() * J.col(2).norm());
          if (det < r.min_det) r.min_det = det, r.min_uvw = uvw;
          folded = folded || det <= 0;
        }
    // The Bernstein coefficients: V⁻¹ applied along each direction.
    for (int d = 0; d < 3; ++d) {
      const int n = static_cast<int>(T[d]->t.size()), s = strides[d];
      for (size_t a = 0; a < c.size(); ++a) {
        const int i = static_cast<int>(a / s) % n;
        const size_t base = a - static_cast<size_t>(i) * s;
        double sum = 0;
        for (int m = 0; m < n; ++m) sum += T[d]->inverse(i, m) * c[base + static_cast<size_t>(m) * s];
        next[a] = sum;
      }
      std::swap(c, next);
    }
    const double bound = *std::min_element(c.begin(), c.end());
    if (folded || bound > tolerance * hadamard || B.depth == max_depth) {
      r.bound = std::min(r.bound, bound);
      if (folded) {
        r.state = -1;
        return r;
      }
      if (!(bound > tolerance * hadamard)) r.state = 0;
      continue;
    }
    for (int octant = 0; octant < 8; ++octant) {
      Box child = B;
      child.depth = B.depth + 1, child.parent_bound = bound;
      for (int d = 0; d < 3; ++d) {
        const double mid = 0.5 * (B.lo[d] + B.hi[d]);
        (octant >> d & 1 ? child.lo[d] : child.hi[d]) = mid;
      }
      boxes.push_back(child);
    }
  }
  return r;
}

}  // namespace

JacobianCertificate certify_jacobian(const Multipatch& mp, int max_depth) {
  if (mp.patches.empty()) throw std::invalid_argument("Jacobian certificate: the multipatch has no patch");
  if (max_depth < 0) throw std::invalid_argument("Jacobian certificate: max_depth must be >= 0");
  JacobianCertificate cert;
  cert.lower_bound = cert.min_det = std::numeric_limits<double>::infinity();
  std::vector<std::unique_ptr<BernsteinTransform>> transforms;  // by degree q
  const auto transform = [&](int q) -> const BernsteinTransform* {
    if (transforms.size() <= static_cast<size_t>(q)) transforms.resize(q + 1);
    if (!transforms[q]) transforms[q] = std::make_unique<BernsteinTransform>(q);
    return transforms[q].get();
  };
  for (size_t p = 0; p < mp.patches.size(); ++p) {
    const TensorVolume& V = mp.patches[p];
    std::array<const BernsteinTransform*, 3> T;
    std::array<std::vector<double>, 3> b;
    for (int d = 0; d < 3; ++d) T[d] = transform(3 * V.bases[d].degree() - 1), b[d] = V.bases[d].breakpoints();
    const size_t e0 = b[0].size() - 1, e1 = b[1].size() - 1, count = e0 * e1 * (b[2].size() - 1);
    std::vector<ElementResult> results(count);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, count), [&](const tbb::blocked_range<size_t>& range) {
      for (size_t e = range.begin(); e < range.end(); ++e) {
        const size_t i = e % e0, j = (e / e0) % e1, k = e / (e0 * e1);
        results[e] = certify_element(V, T, Box{{b[0][i], b[1][j], b[2][k]}, {b[0][i + 1], b[1][j + 1], b[2][k + 1]}, 0},
                                     max_depth);
      }
    });
    for (const ElementResult& r : results) {  // in element order: the same result with any thread count
      ++cert.elements;
      (r.state == 1 ? cert.certified : r.state == -1 ? cert.negative : cert.uncertain) += 1;
      cert.lower_bound = std::min(cert.lower_bound, r.bound);
      if (r.min_det < cert.min_det) cert.min_det = r.min_det, cert.min_patch = static_cast<int>(p), cert.min_uvw = r.min_uvw;
      if (r.state == -1) cert.negative_points.push_back({static_cast<int>(p), r.min_uvw});
    }
  }
  return cert;
}

}  // namespace ballmap
