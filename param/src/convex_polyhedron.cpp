// SPDX-License-Identifier: GPL-3.0-or-later
#include "convex_polyhedron.h"

#include <cmath>

#include <Eigen/Geometry>

namespace ballmap::detail {

namespace {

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

}  // namespace

// Duff et al. 2017, "Building an orthonormal basis, revisited" (branch-free, valid for all unit u).
void plane_frame(const Vector3d& u, Vector3d& e1, Vector3d& e2) {
  const double s = std::copysign(1.0, u.z());
  const double a = -1.0 / (s + u.z());
  const double b = u.x() * u.y() * a;
  e1 = Vector3d(1 + s * u.x() * u.x() * a, s * b, -s * u.x());
  e2 = Vector3d(b, s + u.y() * u.y() * a, -u.y());
}

// Corner v has coordinates (±s) by the bits of v and lies on one plane of each axis; the triple
// (x, y, z) is counter-clockwise seen from outside when the product of the signs is positive.
void ConvexPolyhedron::set_cube(std::span<const Plane> planes, int first, double s) {
  planes_ = planes;
  vertex_.clear();
  for (int v = 0; v < 8; ++v) {
    const bool px = v & 1, py = v & 2, pz = v & 4;
    const int x = first + (px ? 0 : 1), y = first + (py ? 2 : 3), z = first + (pz ? 4 : 5);
    const bool positive = px == (py == pz);
    vertex_.push_back({Vector3d(px ? s : -s, py ? s : -s, pz ? s : -s), 3 * s,
                       positive ? std::array{x, y, z} : std::array{x, z, y}});
  }
  faces_built_ = false;
}

// The point where the polyhedron edge of hole edge e (on planes e.a and e.b, from the removed
// vertex e.v to a kept one) crosses plane k: the three planes' intersection, which keeps the
// relative accuracy of vertices near the origin (their coordinates are as small as the plane
// offsets); where they are nearly dependent, the interpolation along the edge.
Vector3d ConvexPolyhedron::crossing(const Edge& e, int k) const {
  Vector3d x;
  if (intersect(planes_[e.a], planes_[e.b], planes_[k], x)) return x;
  for (int w = 0; w < static_cast<int>(vertex_.size()); ++w) {
    const std::array<int, 3>& p = vertex_[w].planes;
    for (int i = 0; i < 3; ++i)
      if (p[i] == e.b && p[(i + 1) % 3] == e.a) {
        const double sk = side_[w], sr = side_[e.v];
        return vertex_[w].x + (sk / (sk - sr)) * (vertex_[e.v].x - vertex_[w].x);
      }
  }
  return vertex_[e.v].x;  // not reached: every dual edge has its reverse in some vertex
}

// The vertices outside plane k or on it are removed (if some vertex is outside); the edges of their
// triangles whose reverse belongs to a kept vertex bound the hole, and each such a → b gives the
// new vertex (a, b, k), where the polyhedron edge on planes a and b meets plane k: the new face's
// fan. A removed vertex on the plane is that meeting point itself, so a face that lay on the plane
// only by an edge or a vertex leaves the polyhedron with it.
bool ConvexPolyhedron::cut(int k) {
  const Plane& c = planes_[k];
  const int n = static_cast<int>(vertex_.size());
  side_.resize(n);
  bool any_out = false, any_in = false;
  for (int v = 0; v < n; ++v) {
    double s = c.u.dot(vertex_[v].x) - c.d;
    if (std::abs(s) <= kSnap * (vertex_[v].scale + std::abs(c.d))) s = 0;
    side_[v] = s;
    any_out |= s > 0;
    any_in |= s < 0;
  }
  if (!any_out) return true;
  faces_built_ = false;
  if (!any_in) {
    vertex_.clear();
    return false;
  }
  hole_.clear();
  for (int v = 0; v < n; ++v)
    if (side_[v] >= 0) {
      const std::array<int, 3>& p = vertex_[v].planes;
      for (int i = 0; i < 3; ++i) hole_.push_back({p[i], p[(i + 1) % 3], v});
    }
  for (std::size_t i = 0; i < hole_.size(); ++i) {
    if (hole_[i].v < 0) continue;
    for (std::size_t j = i + 1; j < hole_.size(); ++j)
      if (hole_[j].v >= 0 && hole_[j].a == hole_[i].b && hole_[j].b == hole_[i].a) {
        hole_[i].v = hole_[j].v = -1;
        break;
      }
  }
  next_vertex_.clear();
  for (int v = 0; v < n; ++v)
    if (side_[v] < 0) next_vertex_.push_back(vertex_[v]);
  for (const Edge& e : hole_)
    if (e.v >= 0) {
      const Vector3d x = side_[e.v] == 0 ? vertex_[e.v].x : crossing(e, k);
      next_vertex_.push_back({x, x.cwiseAbs().sum(), {e.a, e.b, k}});
    }
  vertex_.swap(next_vertex_);
  return true;
}

// Each vertex enters the fans of its three planes; a fan's entries are chained by (p, x, y) →
// (p, y, z) into loops, one per face (should rounding split a plane's fan, each loop is a face).
std::span<const ConvexPolyhedron::Face> ConvexPolyhedron::faces() {
  if (faces_built_) return faces_;
  faces_built_ = true;
  faces_.clear();
  loop_.clear();
  const int planes = static_cast<int>(planes_.size());
  fan_start_.assign(planes + 1, 0);
  for (const Vertex& v : vertex_)
    for (int p : v.planes) ++fan_start_[p + 1];
  for (int p = 0; p < planes; ++p) fan_start_[p + 1] += fan_start_[p];
  fan_.resize(3 * vertex_.size());
  fill_.assign(fan_start_.begin(), fan_start_.end() - 1);
  for (int v = 0; v < static_cast<int>(vertex_.size()); ++v) {
    const std::array<int, 3>& p = vertex_[v].planes;
    for (int i = 0; i < 3; ++i) fan_[fill_[p[i]]++] = {p[(i + 1) % 3], p[(i + 2) % 3], v};
  }
  used_.assign(fan_.size(), 0);
  for (int p = 0; p < planes; ++p) {
    const int first = fan_start_[p], last = fan_start_[p + 1];
    for (int start = first; start < last; ++start) {
      if (used_[start]) continue;
      const int begin = static_cast<int>(loop_.size());
      int e = start;
      do {
        used_[e] = 1;
        loop_.push_back(fan_[e].v);
        int following = -1;
        for (int f = first; f < last; ++f)
          if (fan_[f].x == fan_[e].y) {
            following = f;
            break;
          }
        e = following;
      } while (e >= 0 && !used_[e]);
      const int size = static_cast<int>(loop_.size()) - begin;
      if (size >= 3) faces_.push_back({p, begin, size});
      else loop_.resize(begin);
    }
  }
  return faces_;
}

int ConvexPolyhedron::edge_plane(int a, int b, int f) const {
  const auto &pa = vertex_[a].planes, &pb = vertex_[b].planes;
  for (int p : pa)
    if (p != f && (p == pb[0] || p == pb[1] || p == pb[2])) return p;
  return -1;
}

bool ConvexPolyhedron::inside_unit_ball() const {
  for (const Vertex& v : vertex_)
    if (!(v.x.squaredNorm() < 1)) return false;
  return true;
}

}  // namespace ballmap::detail
