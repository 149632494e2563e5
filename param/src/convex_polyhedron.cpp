// SPDX-License-Identifier: GPL-3.0-or-later
#include "convex_polyhedron.h"

#include <cmath>

#include <Eigen/Geometry>

namespace ballmap::detail {

namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

// Distances from a cutting plane below this times (|x|_1 + |d|) count as zero: above the
// rounding of a vertex computed from three planes, far below any feature worth keeping.
constexpr double kSnap = 1e-13;

// Intersection of three planes by Cramer's rule, x = (d1 u2×u3 + d2 u3×u1 + d3 u1×u2) / det;
// false if they are too close to having a common direction for it to be accurate.
bool intersect(const Plane& p, const Plane& q, const Plane& c, Vector3d& x) {
  const Vector3d qc = q.u.cross(c.u), cp = c.u.cross(p.u), pq = p.u.cross(q.u);
  const double det = p.u.dot(qc);
  if (!(std::abs(det) > 1e-4)) return false;
  x = (p.d * qc + q.d * cp + c.d * pq) / det;
  return true;
}

// A monotone stand-in for the polar angle of (x, y), in [0, 4).
double pseudo_angle(double x, double y) {
  const double l = std::abs(x) + std::abs(y);
  if (l == 0) return 0;
  const double t = y / l;  // in [-1, 1]
  return x >= 0 ? (t >= 0 ? t : 4 + t) : 2 - t;
}

}  // namespace

// Duff et al. 2017, "Building an orthonormal basis, revisited" (branch-free, valid for all unit u).
void plane_frame(const Vector3d& u, Vector3d& e1, Vector3d& e2) {
  const double s = std::copysign(1.0, u.z());
  const double a = -1.0 / (s + u.z());
  const double b = u.x() * u.y() * a;
  e1 = Vector3d(1 + s * u.x() * u.x() * a, s * b, -s * u.x());
  e2 = Vector3d(b, s + u.y() * u.y() * a, -u.y());
}

void ConvexPolyhedron::set_cube(std::span<const Plane> planes, int first, double s) {
  planes_ = planes;
  vertex_.clear();
  live_.clear();
  for (int v = 0; v < 8; ++v) {
    const bool px = v & 1, py = v & 2, pz = v & 4;
    vertex_.push_back({Vector3d(px ? s : -s, py ? s : -s, pz ? s : -s), 3 * s,
                       {first + (px ? 0 : 1), first + (py ? 2 : 3), first + (pz ? 4 : 5)}});
    live_.push_back(v);
  }
  side_.assign(8, 0);
  in_cap_.assign(8, 0);
  // Corner v has coordinates (±s) by the bits of v; each loop is counter-clockwise from outside.
  static constexpr int kLoops[6][4] = {{1, 3, 7, 5}, {0, 4, 6, 2}, {2, 6, 7, 3},
                                       {0, 1, 5, 4}, {4, 5, 7, 6}, {0, 2, 3, 1}};
  faces_.clear();
  loop_.clear();
  for (int f = 0; f < 6; ++f) {
    faces_.push_back({first + f, static_cast<int>(loop_.size()), 4});
    loop_.insert(loop_.end(), kLoops[f], kLoops[f] + 4);
  }
}

// The vertex where edge (a, b) crosses plane k, shared by the two faces of the edge. The edge lies
// on the two planes that a and b have in common; intersecting them with plane k keeps the
// relative accuracy of vertices near the origin (their coordinates are as small as the plane
// offsets). Without two common planes (a degenerate vertex) or when the three are nearly
// dependent, it interpolates along the edge.
int ConvexPolyhedron::crossing_vertex(int a, int b, int k) {
  if (a > b) std::swap(a, b);
  for (const Crossing& c : crossings_)
    if (c.a == a && c.b == b) return c.v;
  const Vertex &va = vertex_[a], &vb = vertex_[b];
  int common[2], count = 0;
  for (int p : va.planes)
    if (p >= 0 && count < 2 && (p == vb.planes[0] || p == vb.planes[1] || p == vb.planes[2])) common[count++] = p;
  Vertex x{Vector3d::Zero(), 0, {count > 0 ? common[0] : -1, count > 1 ? common[1] : -1, k}};
  if (count < 2 || !intersect(planes_[common[0]], planes_[common[1]], planes_[k], x.x)) {
    const double sa = side_[a], sb = side_[b];
    x.x = va.x + (sa / (sa - sb)) * (vb.x - va.x);
  }
  x.scale = x.x.cwiseAbs().sum();
  const int v = static_cast<int>(vertex_.size());
  vertex_.push_back(x);
  side_.push_back(0);
  in_cap_.push_back(0);
  new_live_.push_back(v);
  crossings_.push_back({a, b, v});
  return v;
}

int ConvexPolyhedron::edge_plane(int a, int b, int f) const {
  const auto &pa = vertex_[a].planes, &pb = vertex_[b].planes;
  for (int p : pa)
    if (p >= 0 && p != f && (p == pb[0] || p == pb[1] || p == pb[2])) return p;
  return -1;
}

bool ConvexPolyhedron::inside_unit_ball() const {
  for (int v : live_)
    if (!(vertex_[v].x.squaredNorm() < 1)) return false;
  return true;
}

void ConvexPolyhedron::add_to_cap(int v) {
  if (in_cap_[v]) return;
  in_cap_[v] = 1;
  cap_.push_back(v);
}

// The new face on plane k: the vertices on it, in counter-clockwise order about their mean in
// the plane's frame (they are in convex position).
void ConvexPolyhedron::append_cap(int k) {
  for (int v : cap_) in_cap_[v] = 0;
  if (cap_.size() < 3) return;
  Vector3d e1, e2;
  plane_frame(planes_[k].u, e1, e2);
  const Vector3d foot = planes_[k].d * planes_[k].u;
  Vector2d mean = Vector2d::Zero();
  cap_point_.clear();
  for (int v : cap_) {
    const Vector3d x = vertex_[v].x - foot;
    cap_point_.emplace_back(x.dot(e1), x.dot(e2));
    mean += cap_point_.back();
  }
  mean /= static_cast<double>(cap_.size());
  cap_order_.clear();
  for (std::size_t i = 0; i < cap_.size(); ++i) {
    const Vector2d y = cap_point_[i] - mean;
    cap_order_.push_back({pseudo_angle(y.x(), y.y()), cap_[i]});
  }
  // Insertion sort: a cap has a handful of vertices.
  for (std::size_t i = 1; i < cap_order_.size(); ++i)
    for (std::size_t j = i; j > 0 && cap_order_[j].first < cap_order_[j - 1].first; --j)
      std::swap(cap_order_[j], cap_order_[j - 1]);
  const int begin = static_cast<int>(loop_.size());
  for (const auto& entry : cap_order_) loop_.push_back(entry.second);
  new_faces_.push_back({k, begin, static_cast<int>(cap_order_.size())});
}

// Sutherland–Hodgman on every face that has a vertex outside, the new vertices shared through
// `crossings_`; then the cap face on plane k through the vertices on it.
bool ConvexPolyhedron::cut(int k) {
  const Plane& c = planes_[k];
  bool any_out = false, any_kept = false;
  for (int v : live_) {
    double s = c.u.dot(vertex_[v].x) - c.d;
    if (std::abs(s) <= kSnap * (vertex_[v].scale + std::abs(c.d))) s = 0;
    side_[v] = s;
    (s > 0 ? any_out : any_kept) = true;
  }
  if (!any_out) return true;
  if (!any_kept) {
    faces_.clear();
    live_.clear();
    return false;
  }
  new_faces_.clear();
  new_live_.clear();
  cap_.clear();
  crossings_.clear();
  for (int v : live_)
    if (side_[v] <= 0) new_live_.push_back(v);
  for (const Face& f : faces_) {
    bool outside = false;
    for (int i = 0; i < f.size && !outside; ++i) outside = side_[loop_[f.begin + i]] > 0;
    if (!outside) {
      new_faces_.push_back(f);
      continue;
    }
    const int begin = static_cast<int>(loop_.size());
    int a = loop_[f.begin + f.size - 1];
    for (int i = 0; i < f.size; ++i) {
      const int b = loop_[f.begin + i];
      const double sa = side_[a], sb = side_[b];
      if (sa <= 0) {
        loop_.push_back(a);
        if (sa == 0) add_to_cap(a);
      }
      if ((sa < 0 && sb > 0) || (sa > 0 && sb < 0)) {
        const int x = crossing_vertex(a, b, k);
        loop_.push_back(x);
        add_to_cap(x);
      }
      a = b;
    }
    const int size = static_cast<int>(loop_.size()) - begin;
    if (size >= 3)
      new_faces_.push_back({f.plane, begin, size});
    else
      loop_.resize(begin);
  }
  append_cap(k);
  faces_.swap(new_faces_);
  live_.swap(new_live_);
  return !faces_.empty();
}

}  // namespace ballmap::detail
