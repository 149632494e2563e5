// SPDX-License-Identifier: GPL-3.0-or-later
#include "clipped_disk.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>
#include <vector>

namespace ballmap::detail {

namespace {

using Eigen::Vector2d;

// A G farther from the foot point than this times its perimeter (it spans under a degree) gets its
// solid angle from a fan from its own boundary (see clipped_disk_integrals).
constexpr double kFarFromFoot = 64;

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

// Solid angle of the triangle (a, p, q) of the plane seen from the viewpoint at height h over the
// origin (Van Oosterom–Strackee with R = (y, h)); the triple product h (p - a)×(q - a) comes from
// the edge vectors, so a small triangle far from the origin keeps its relative accuracy.
double apex_triangle_solid_angle(const Vector2d& a, const Vector2d& p, const Vector2d& q, double h) {
  const double h2 = h * h;
  const double la = std::sqrt(a.squaredNorm() + h2), lp = std::sqrt(p.squaredNorm() + h2),
               lq = std::sqrt(q.squaredNorm() + h2);
  const double denominator = la * lp * lq + (a.dot(p) + h2) * lq + (a.dot(q) + h2) * lp + (p.dot(q) + h2) * la;
  return 2 * std::atan2(h * cross(p - a, q - a), denominator);
}

// Solid angle of the circular segment between the chord p→q of the circle |y| = r and its arc of
// angle θ (counter-clockwise), seen from height h with r² + h² = 1: the sector's (1 - h)θ less the
// triangle (0, p, q), whose Van Oosterom–Strackee formula reduces with |p| = |q| = r to
// tan(Ω/2) = k sin θ / (1 + k cos θ), k = (1 - h)/(1 + h).
double segment_solid_angle(double theta, double h) {
  const double k = (1 - h) / (1 + h);
  return (1 - h) * theta - 2 * std::atan2(k * std::sin(theta), 1 + k * std::cos(theta));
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
  double twice_area = 0, twelve_polar = 0, triangle_solid = 0;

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
};

// The signed angle from p to q seen from the origin, in (-π, π]; q - p is exact when p and q are
// close (Sterbenz), so a small angle between vectors of length ~1 keeps its relative accuracy.
double angle_between(const Vector2d& p, const Vector2d& q) { return std::atan2(cross(p, q - p), p.dot(q)); }

// A piece of the polygon's boundary: inside the disk (a chord of ∂G) or outside it.
struct BoundaryPiece {
  Vector2d from, to;
  bool chord;
};

// ∂G's arcs: each runs between the point where ∂G leaves the circle and the point where it comes
// back, and subtends the angle of the polygon's path outside the disk between them. Summed piece by
// piece, that angle carries each piece's rounding (vectors of length ~1 subtending small angles);
// it is taken instead from the run's two ends, on the branch the sum selects.
// Calls arc(from, to, θ) for each arc and chord(from, to) for each chord, in order along ∂G;
// returns false if ∂G has no chord (G is empty or the whole disk: then the pieces' angles sum to
// 0 or 2π).
template <class Arc, class Chord>
bool walk_boundary(std::span<const BoundaryPiece> pieces, Arc&& arc, Chord&& chord) {
  const std::size_t n = pieces.size();
  std::size_t start = n;  // a chord that follows an outside piece, else any chord
  for (std::size_t k = 0; k < n; ++k)
    if (pieces[k].chord) {
      if (start == n) start = k;
      if (!pieces[(k + n - 1) % n].chord) {
        start = k;
        break;
      }
    }
  if (start == n) return false;
  for (std::size_t m = 0; m < n;) {
    const BoundaryPiece& first = pieces[(start + m) % n];
    if (first.chord) {
      chord(first.from, first.to);
      ++m;
      continue;
    }
    double sum = 0;
    Vector2d to = first.to;
    for (; m < n && !pieces[(start + m) % n].chord; ++m) {
      sum += angle_between(pieces[(start + m) % n].from, pieces[(start + m) % n].to);
      to = pieces[(start + m) % n].to;
    }
    const double direct = angle_between(first.from, to);
    arc(first.from, to, direct + 2 * std::numbers::pi * std::round((sum - direct) / (2 * std::numbers::pi)));
  }
  return true;
}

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
  thread_local std::vector<BoundaryPiece> pieces;
  pieces.clear();
  // G's perimeter, and the largest distance by which the foot point lies outside a chord's line.
  double perimeter = 0, outside = 0;
  const std::size_t n = polygon.size();
  for (std::size_t k = 0; k < n; ++k) {
    const Vector2d& a = polygon[k];
    const Vector2d& b = polygon[k + 1 == n ? 0 : k + 1];
    const Vector2d e = b - a;
    double t_in, t_out;
    if (!inside_interval(a, e, r, t_in, t_out)) {
      pieces.push_back({a, b, false});
      continue;
    }
    const Vector2d p = t_in > 0 ? Vector2d(a + t_in * e) : a;
    const Vector2d q = t_out < 1 ? Vector2d(a + t_out * e) : b;
    if (t_in > 0) pieces.push_back({a, p, false});
    sums.add_segment(p, q, edge_offset[k], h);
    pieces.push_back({p, q, true});
    if (t_out < 1) pieces.push_back({q, b, false});
    perimeter += (q - p).norm();
    outside = std::max(outside, -(std::isnan(edge_offset[k]) ? cross(a, b) / e.norm() : edge_offset[k]));
  }
  double arcs = 0;
  bool has_arc = false;
  const bool has_chord = walk_boundary(
      pieces,
      [&](const Vector2d&, const Vector2d&, double theta) {
        arcs += theta;
        perimeter += r * std::abs(theta);
        has_arc = true;
      },
      [](const Vector2d&, const Vector2d&) {});
  if (!has_chord) {  // ∂polygon misses the disk: it winds around it once or not at all
    for (const BoundaryPiece& piece : pieces) arcs += angle_between(piece.from, piece.to);
    arcs = 2 * std::numbers::pi * std::round(arcs / (2 * std::numbers::pi));
  }
  const double r2 = r * r;
  DiskIntegrals g;
  g.area = sums.twice_area / 2 + r2 * arcs / 2;
  g.polar_moment = sums.twelve_polar / 12 + r2 * r2 * arcs / 4;
  g.solid_angle = sums.triangle_solid + (1 - h) * arcs;
  // The fans from the foot point span angles as large as G's distance from it, and carry the
  // rounding of G's unit-size coordinates: ~1e-16 absolute, as much as the whole solid angle of a
  // side facet of a cell 10⁻⁴ across at the sphere (~1e-12). For a G that reaches the circle far
  // from the foot point, the fan from the point of ∂G nearest the foot point (which does not depend
  // on the plane's frame, so two cells sharing the facet take the same) keeps every piece as small
  // as G. Elsewhere the fans from the foot point stay: their edge offsets keep the jump across a
  // chord through the foot point exact, and a facet that two cells share gets the same solid angle
  // from both where their vertices carry more rounding than their planes (many planes nearly
  // through a point).
  if (has_arc && outside > kFarFromFoot * perimeter) {
    Vector2d apex = Vector2d::Zero();
    double nearest = std::numeric_limits<double>::infinity();
    for (const BoundaryPiece& piece : pieces)
      if (piece.chord)
        for (const Vector2d& y : {piece.from, piece.to})
          if (y.squaredNorm() < nearest) nearest = y.squaredNorm(), apex = y;
    double fan = 0;
    walk_boundary(
        pieces,
        [&](const Vector2d& p, const Vector2d& q, double theta) {
          fan += apex_triangle_solid_angle(apex, p, q, h) + segment_solid_angle(theta, h);
        },
        [&](const Vector2d& p, const Vector2d& q) { fan += apex_triangle_solid_angle(apex, p, q, h); });
    g.solid_angle = fan;
  }
  return g;
}

}  // namespace ballmap::detail
