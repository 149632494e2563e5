// SPDX-License-Identifier: GPL-3.0-or-later
#include "clipped_disk.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace ballmap::detail {

namespace {

using Eigen::Vector2d;

double cross(const Vector2d& p, const Vector2d& q) { return p.x() * q.y() - p.y() * q.x(); }

// The fan from the origin over a straight boundary piece p→q is the triangle (0, p, q); c = p×q.
// Its area is c/2 and its polar moment ∫|y|² dA = c(|p|² + |q|² + p·q)/12.
// Its solid angle seen from the viewpoint at height h over the origin is the Van Oosterom–Strackee
// formula for the vectors R0 = (0, h), Rp = (p, h), Rq = (q, h): tan(Ω/2) = R0·(Rp×Rq) / (|R0||Rp||Rq| +
// (R0·Rp)|Rq| + (R0·Rq)|Rp| + (Rp·Rq)|R0|); dividing through by h leaves
//   tan(Ω/2) = (p×q) / (h(|Rp| + |Rq|) + |Rp||Rq| + Rp·Rq),
// which stays valid at h = 0 (Ω is then the angle p, q subtend at the origin). When Rp·Rq < 0, the
// sum |Rp||Rq| + Rp·Rq cancels; it equals |Rp×Rq|² / (|Rp||Rq| - Rp·Rq), with |Rp×Rq|² =
// h²|p - q|² + (p×q)², which does not.
double triangle_solid_angle(const Vector2d& p, const Vector2d& q, double c, double h) {
  const double h2 = h * h;
  const double lp = std::sqrt(p.squaredNorm() + h2), lq = std::sqrt(q.squaredNorm() + h2);
  const double dot = p.dot(q) + h2;
  const double sum = dot >= 0 ? lp * lq + dot : (h2 * (p - q).squaredNorm() + c * c) / (lp * lq - dot);
  return 2 * std::atan2(c, h * (lp + lq) + sum);
}

// Parameters t_in < t_out of the part of the segment a + t e, t in [0, 1], inside the circle
// |y| = r; false if there is none. Roots of |a + t e|² = r² in the cancellation-free form.
bool inside_interval(const Vector2d& a, const Vector2d& e, double r, double& t_in, double& t_out) {
  const double A = e.squaredNorm(), B = a.dot(e), C = a.squaredNorm() - r * r;
  const double disc = B * B - A * C;
  if (!(A > 0) || !(disc > 0)) return false;
  const double q = -(B + std::copysign(std::sqrt(disc), B));
  double t1 = q / A, t2 = C / q;
  if (t1 > t2) std::swap(t1, t2);
  t_in = std::max(t1, 0.0);
  t_out = std::min(t2, 1.0);
  return t_in < t_out;
}

// Green's theorem in polar form about the origin: ∫_G f dA = ∮_{∂G} F(ρ, θ) dθ with F(ρ, θ) =
// ∫_0^ρ f(s, θ) s ds, i.e. the signed sum of the fans from the origin over the boundary pieces.
// ∂G consists of the parts of the polygon's edges inside the disk and of circle arcs; the arc
// between a point where ∂polygon leaves the disk and the point where it comes back subtends the
// same signed angle at the origin as the polygon path outside (the region between them does not
// contain the origin), so each edge part outside the disk contributes the sector it subtends:
// area r²Δθ/2, polar moment r⁴Δθ/4, solid angle (1 - h/√(h² + r²))Δθ = (1 - h)Δθ.
struct FanSums {
  double twice_area = 0, twelve_polar = 0, triangle_solid = 0, arc_angle = 0;

  // c = p×q = (signed distance of the line from the origin) × |q - p|.
  double add_fan(const Vector2d& p, const Vector2d& q, double offset) {
    const double c = std::isnan(offset) ? cross(p, q) : offset * (q - p).norm();
    twice_area += c;
    twelve_polar += c * (p.squaredNorm() + q.squaredNorm() + p.dot(q));
    return c;
  }
  void add_segment(const Vector2d& p, const Vector2d& q, double offset, double h) {
    triangle_solid += triangle_solid_angle(p, q, add_fan(p, q, offset), h);
  }
  void add_arc(const Vector2d& p, const Vector2d& q) { arc_angle += std::atan2(cross(p, q), p.dot(q)); }
};

}  // namespace

double polygon_solid_angle(std::span<const Vector2d> polygon, double h) {
  double omega = 0;
  for (std::size_t k = 0; k < polygon.size(); ++k) {
    const Vector2d& p = polygon[k];
    const Vector2d& q = polygon[k + 1 == polygon.size() ? 0 : k + 1];
    omega += triangle_solid_angle(p, q, cross(p, q), h);
  }
  return omega;
}

DiskIntegrals polygon_integrals(std::span<const Vector2d> polygon, std::span<const double> edge_offset) {
  FanSums sums;
  for (std::size_t k = 0; k < polygon.size(); ++k)
    sums.add_fan(polygon[k], polygon[k + 1 == polygon.size() ? 0 : k + 1], edge_offset[k]);
  DiskIntegrals g;
  g.area = sums.twice_area / 2;
  g.polar_moment = sums.twelve_polar / 12;
  return g;
}

DiskIntegrals clipped_disk_integrals(std::span<const Vector2d> polygon, std::span<const double> edge_offset,
                                     double r, double h) {
  FanSums sums;
  const std::size_t n = polygon.size();
  for (std::size_t k = 0; k < n; ++k) {
    const Vector2d& a = polygon[k];
    const Vector2d& b = polygon[k + 1 == n ? 0 : k + 1];
    const Vector2d e = b - a;
    double t_in, t_out;
    if (!inside_interval(a, e, r, t_in, t_out)) {
      sums.add_arc(a, b);
      continue;
    }
    const Vector2d p = t_in > 0 ? Vector2d(a + t_in * e) : a;
    const Vector2d q = t_out < 1 ? Vector2d(a + t_out * e) : b;
    if (t_in > 0) sums.add_arc(a, p);
    sums.add_segment(p, q, edge_offset[k], h);
    if (t_out < 1) sums.add_arc(q, b);
  }
  const double r2 = r * r;
  DiskIntegrals g;
  g.area = sums.twice_area / 2 + r2 * sums.arc_angle / 2;
  g.polar_moment = sums.twelve_polar / 12 + r2 * r2 * sums.arc_angle / 4;
  g.solid_angle = sums.triangle_solid + (1 - h) * sums.arc_angle;
  return g;
}

}  // namespace ballmap::detail
