// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/fit/ball_locator.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "ballmap/core/boundary.h"
#include "ballmap/core/geometry.h"
#include "ballmap/core/topology.h"

namespace ballmap {

namespace {

constexpr double kInsideTol = 1e-12;

// The closest point of triangle abc to p as barycentric coordinates (Ericson, Real-Time
// Collision Detection 5.1.5).
Eigen::Vector3d closest_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                    const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return {1, 0, 0};
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return {0, 1, 0};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    return {1 - v, v, 0};
  }
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return {0, 0, 1};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    return {1 - w, 0, w};
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return {0, 1 - w, w};
  }
  const double denom = 1 / (va + vb + vc), v = vb * denom, w = vc * denom;
  return {1 - v - w, v, w};
}

// Barycentric coordinates of p in tet abcd by signed volumes (they sum to 1 up to round-off).
Eigen::Vector4d tet_barycentric(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                const Eigen::Vector3d& c, const Eigen::Vector3d& d) {
  Eigen::Vector4d l(signed_volume(p, b, c, d), signed_volume(a, p, c, d), signed_volume(a, b, p, d),
                    signed_volume(a, b, c, p));
  return l / l.sum();
}

}  // namespace

BallLocator::BallLocator(const TetMesh& mesh, int cells) : mesh_(mesh) {
  if (mesh.num_tets() == 0) throw std::invalid_argument("ball locator: empty mesh");
  cells_ = cells > 0 ? cells : std::max(1, static_cast<int>(std::ceil(0.7 * std::cbrt(mesh.num_tets()))));
  const Eigen::Vector3d lo = mesh.V.colwise().minCoeff(), hi = mesh.V.colwise().maxCoeff();
  h_ = (hi - lo).maxCoeff() * (1 + 1e-9) / cells_;
  lo_ = 0.5 * (lo + hi) - 0.5 * cells_ * h_ * Eigen::Vector3d::Ones();

  // Bucket the items whose bounding boxes (of `corners` vertices each) meet each cell, in CSR form.
  const auto bucket = [&](int count, int corners, const auto& vertex, std::vector<int>& offset, std::vector<int>& list) {
    std::vector<std::array<Eigen::Vector3i, 2>> range(count);
    offset.assign(static_cast<size_t>(cells_) * cells_ * cells_ + 1, 0);
    for (int e = 0; e < count; ++e) {
      Eigen::Vector3d a = mesh_.V.row(vertex(e, 0)), b = a;
      for (int c = 1; c < corners; ++c) {
        a = a.cwiseMin(mesh_.V.row(vertex(e, c)).transpose());
        b = b.cwiseMax(mesh_.V.row(vertex(e, c)).transpose());
      }
      range[e] = {cell_of(a), cell_of(b)};
      for (int k = range[e][0](2); k <= range[e][1](2); ++k)
        for (int j = range[e][0](1); j <= range[e][1](1); ++j)
          for (int i = range[e][0](0); i <= range[e][1](0); ++i) ++offset[cell_index(i, j, k) + 1];
    }
    for (size_t c = 1; c < offset.size(); ++c) offset[c] += offset[c - 1];
    list.resize(offset.back());
    std::vector<int> fill(offset.begin(), offset.end() - 1);
    for (int e = 0; e < count; ++e)
      for (int k = range[e][0](2); k <= range[e][1](2); ++k)
        for (int j = range[e][0](1); j <= range[e][1](1); ++j)
          for (int i = range[e][0](0); i <= range[e][1](0); ++i) list[fill[cell_index(i, j, k)]++] = e;
  };
  bucket(mesh_.num_tets(), 4, [&](int t, int c) { return mesh_.T(t, c); }, tet_offset_, tet_list_);

  const std::vector<TetFace> faces = sorted_tet_faces(mesh_.T);
  for (size_t i = 0; i < faces.size();) {
    size_t j = i + 1;
    while (j < faces.size() && faces[j].key == faces[i].key) ++j;
    if (j - i == 1) {
      tri_tet_.push_back(faces[i].tet);
      tri_local_.push_back(faces[i].local);
    }
    i = j;
  }
  bucket(static_cast<int>(tri_tet_.size()), 3,
         [&](int f, int c) { return mesh_.T(tri_tet_[f], kTetFaces[tri_local_[f]][c]); }, tri_offset_, tri_list_);

  // The widest sphere-polyhedron gap is at most 1 - (the smallest distance of a triangle's plane).
  double gap = 0;
  for (size_t f = 0; f < tri_tet_.size(); ++f) {
    const auto v = [&](int c) -> Eigen::Vector3d { return mesh_.V.row(mesh_.T(tri_tet_[f], kTetFaces[tri_local_[f]][c])); };
    const Eigen::Vector3d n = (v(1) - v(0)).cross(v(2) - v(0));
    if (n.norm() > 0) gap = std::max(gap, 1 - std::abs(n.normalized().dot(v(0))));
  }
  gap_ = gap;
  layer_ = gap >= 0.5 ? 0 : std::min(1.0, std::max(0.1, 4 * gap));
}

double BallLocator::polyhedron_radius(const Eigen::Vector3d& w) const {
  const auto vertex = [&](int t, int c) -> Eigen::Vector3d { return mesh_.V.row(mesh_.T(t, c)); };
  // The hit point tω, t in [1 - gap, 1], lies in the bounding box of its triangle, so in a cell of
  // the box of cells spanned by the ray's two ends.
  const Eigen::Vector3i c0 = cell_of((1 - gap_) * w), c1 = cell_of((1 + 1e-9) * w);
  const Eigen::Vector3i lo = c0.cwiseMin(c1), hi = c0.cwiseMax(c1);
  for (int k = lo(2); k <= hi(2); ++k)
    for (int j = lo(1); j <= hi(1); ++j)
      for (int i = lo(0); i <= hi(0); ++i) {
        const int q = cell_index(i, j, k);
        for (int e = tri_offset_[q]; e < tri_offset_[q + 1]; ++e) {
          const int f = tri_list_[e], t = tri_tet_[f];
          const int* slot = kTetFaces[tri_local_[f]];
          const Eigen::Vector3d a = vertex(t, slot[0]), b = vertex(t, slot[1]), c = vertex(t, slot[2]);
          const Eigen::Vector3d n = (b - a).cross(c - a);
          const double denom = w.dot(n);  // = ω·(b×c) + ω·(c×a) + ω·(a×b): the ray's barycentric weights
          if (denom == 0) continue;
          const double s0 = w.dot(b.cross(c)) / denom, s1 = w.dot(c.cross(a)) / denom, s2 = w.dot(a.cross(b)) / denom;
          const double r = a.dot(n) / denom;
          if (r > 0 && std::min({s0, s1, s2}) >= -kInsideTol) return r;
        }
      }
  throw std::invalid_argument("ball locator: the ray in direction (" + std::to_string(w(0)) + ", " +
                              std::to_string(w(1)) + ", " + std::to_string(w(2)) +
                              ") hits no boundary triangle (the boundary is not star-shaped about the origin)");
}

RowMatrixX3d BallLocator::pull_onto_polyhedron(const RowMatrixX3d& X, std::vector<char>* in_gap) const {
  RowMatrixX3d Y(X.rows(), 3);
  if (in_gap) in_gap->assign(X.rows(), 0);
  tbb::parallel_for(tbb::blocked_range<Eigen::Index>(0, X.rows(), 1024), [&](const tbb::blocked_range<Eigen::Index>& range) {
    for (Eigen::Index i = range.begin(); i < range.end(); ++i) {
      const Eigen::Vector3d x = X.row(i);
      const double rho = x.norm();
      if (rho > 1 + 1e-9)
        throw std::invalid_argument("ball locator: point " + std::to_string(i) + " lies outside the unit ball (|x| = " +
                                    std::to_string(rho) + ")");
      const double beta = layer_ == 0 ? 1 : std::clamp((rho - 1 + layer_) / layer_, 0.0, 1.0);
      if (beta == 0 || rho == 0) {
        Y.row(i) = x.transpose();
        continue;
      }
      const double r = polyhedron_radius(x / rho);
      Y.row(i) = (1 + (r - 1) * beta) * x.transpose();
      if (in_gap) (*in_gap)[i] = rho > r;
    }
  });
  return Y;
}

Eigen::Vector3i BallLocator::cell_of(const Eigen::Vector3d& x) const {
  Eigen::Vector3i c;
  for (int d = 0; d < 3; ++d)
    c(d) = std::clamp(static_cast<int>(std::floor((x(d) - lo_(d)) / h_)), 0, cells_ - 1);
  return c;
}

BallLocator::Hit BallLocator::locate_one(const Eigen::Vector3d& x) const {
  const auto vertex = [&](int t, int c) -> Eigen::Vector3d { return mesh_.V.row(mesh_.T(t, c)); };
  const Eigen::Vector3i c = cell_of(x);
  const int cell = cell_index(c(0), c(1), c(2));
  // The candidate whose smallest barycentric coordinate is largest: inside if that is >= -tol.
  Hit best{-1, {}, false};
  double best_min = -std::numeric_limits<double>::infinity();
  for (int i = tet_offset_[cell]; i < tet_offset_[cell + 1] && best_min < 0; ++i) {
    const int t = tet_list_[i];
    const Eigen::Vector4d l = tet_barycentric(x, vertex(t, 0), vertex(t, 1), vertex(t, 2), vertex(t, 3));
    if (l.minCoeff() > best_min) {
      best_min = l.minCoeff();
      best = {t, l, false};
    }
  }
  if (best_min >= -kInsideTol) return best;

  // Outside: the closest boundary triangle, searching rings of cells until no farther cell can hold a closer one.
  double best_d2 = std::numeric_limits<double>::infinity();
  for (int r = 0;; ++r) {
    const Eigen::Vector3i a = (c.array() - r).max(0), b = (c.array() + r).min(cells_ - 1);
    for (int k = a(2); k <= b(2); ++k)
      for (int j = a(1); j <= b(1); ++j)
        for (int i = a(0); i <= b(0); ++i) {
          if (std::max({std::abs(i - c(0)), std::abs(j - c(1)), std::abs(k - c(2))}) != r) continue;
          const int q = cell_index(i, j, k);
          for (int e = tri_offset_[q]; e < tri_offset_[q + 1]; ++e) {
            const int f = tri_list_[e], t = tri_tet_[f];
            const int* slot = kTetFaces[tri_local_[f]];
            const Eigen::Vector3d l = closest_on_triangle(x, vertex(t, slot[0]), vertex(t, slot[1]), vertex(t, slot[2]));
            const Eigen::Vector3d y = l(0) * vertex(t, slot[0]) + l(1) * vertex(t, slot[1]) + l(2) * vertex(t, slot[2]);
            const double d2 = (x - y).squaredNorm();
            if (d2 < best_d2) {
              best_d2 = d2;
              best = {t, Eigen::Vector4d::Zero(), true};
              for (int s = 0; s < 3; ++s) best.bary(slot[s]) = l(s);
            }
          }
        }
    // Every triangle not yet seen lies in cells outside the searched box, at least `reach` away.
    double reach = std::numeric_limits<double>::infinity();
    for (int d = 0; d < 3; ++d) {
      if (a(d) > 0) reach = std::min(reach, x(d) - (lo_(d) + a(d) * h_));
      if (b(d) < cells_ - 1) reach = std::min(reach, lo_(d) + (b(d) + 1) * h_ - x(d));
    }
    if (best.tet >= 0 && best_d2 <= reach * reach) return best;
    if (reach == std::numeric_limits<double>::infinity()) return best;  // the whole grid searched
  }
}

BallLocation BallLocator::locate(const RowMatrixX3d& X) const {
  BallLocation loc;
  const int n = static_cast<int>(X.rows());
  loc.tet.resize(n);
  loc.bary.resize(n, 4);
  loc.outside.assign(n, 0);
  std::atomic<long> outside{0};
  tbb::parallel_for(tbb::blocked_range<int>(0, n, 1024), [&](const tbb::blocked_range<int>& range) {
    long local = 0;
    for (int i = range.begin(); i < range.end(); ++i) {
      const Hit hit = locate_one(X.row(i).transpose());
      loc.tet(i) = hit.tet;
      loc.bary.row(i) = hit.bary.transpose();
      loc.outside[i] = hit.outside;
      local += hit.outside;
    }
    outside += local;
  });
  loc.num_outside = outside;
  return loc;
}

Eigen::MatrixXd barycentric_interpolate(const RowMatrixX4i& T, const BallLocation& loc, const Eigen::MatrixXd& values) {
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(loc.tet.size(), values.cols());
  for (int i = 0; i < loc.tet.size(); ++i)
    for (int j = 0; j < 4; ++j) out.row(i) += loc.bary(i, j) * values.row(T(loc.tet(i), j));
  return out;
}

}  // namespace ballmap
