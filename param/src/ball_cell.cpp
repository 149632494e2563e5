// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/param/ball_cell.h"

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "clipped_disk.h"
#include "convex_polyhedron.h"

namespace ballmap {

namespace {

using detail::ConvexPolyhedron;
using detail::DiskIntegrals;
using detail::Plane;
using Eigen::Vector2d;
using Eigen::Vector3d;

constexpr double kPi = std::numbers::pi;

// A plane nearer the origin than this is taken to pass through it (d = 0). The sphere's area below
// is a sum of solid angles seen from the origin; that of a facet at distance d varies on the scale
// d near its foot point, so for tiny d rounding in the cell's vertices would be amplified by 1/d,
// while a facet with d = 0 exactly subtends nothing. Moving a plane by less than 1e-13 changes
// the results by less than 1e-13 × its facet area.
constexpr double kOriginSnap = 1e-13;

// The bounding cube |x_k| <= 2: its faces are outside B and never contribute.
constexpr double kCube = 2;

struct Workspace {
  std::vector<Plane> planes;       // the cutting planes, then the six cube planes
  std::vector<int> input;          // input index of each cutting plane
  std::vector<Plane> cone_planes;  // the planes through the origin, then the six cube planes
  ConvexPolyhedron cell, cone;
  std::vector<Vector2d> polygon;
  std::vector<double> offset;
};

void check_finite(std::span<const HalfSpace> halfspaces) {
  for (std::size_t k = 0; k < halfspaces.size(); ++k) {
    const HalfSpace& s = halfspaces[k];
    if (!s.n.allFinite() || !std::isfinite(s.b))
      throw std::invalid_argument("ball_cell: half-space " + std::to_string(k) + " (id " + std::to_string(s.id) +
                                  ") has a non-finite normal or offset");
  }
}

// Unit-normal planes of the half-spaces that cut B's interior (|d| < 1), into ws.planes and
// ws.input; false if P ∩ B has no interior because some half-space misses the open ball
// (d <= -1, or n = 0 with b < 0). `origin_inside`: whether the origin is in P (the dropped
// half-spaces contain B, hence the origin); `origin_on_plane`: whether some plane passes through it.
bool cutting_planes(std::span<const HalfSpace> halfspaces, Workspace& ws, bool& origin_inside,
                    bool& origin_on_plane) {
  ws.planes.clear();
  ws.input.clear();
  origin_inside = true;
  origin_on_plane = false;
  for (std::size_t k = 0; k < halfspaces.size(); ++k) {
    const HalfSpace& s = halfspaces[k];
    const double len = s.n.norm();
    if (len == 0) {
      if (s.b < 0) return false;
      continue;
    }
    double d = s.b / len;
    if (d <= -1) return false;
    if (d >= 1) continue;
    if (std::abs(d) < kOriginSnap) d = 0;
    origin_inside &= d >= 0;
    origin_on_plane |= d == 0;
    ws.planes.push_back({s.n / len, d});
    ws.input.push_back(static_cast<int>(k));
  }
  return true;
}

// Solid angle of the cone T = ∩ {u·x <= 0} over the planes through the origin (P's tangent cone at
// the origin, which lies in P): the solid angles of the faces of T ∩ [-1, 1]³ on the cube's
// faces, each at distance 1 from the origin (the faces through the origin subtend nothing).
double tangent_cone_solid_angle(Workspace& ws) {
  ws.cone_planes.clear();
  for (const Plane& p : ws.planes)
    if (p.d == 0) ws.cone_planes.push_back(p);
  const int m = static_cast<int>(ws.cone_planes.size());
  for (int axis = 0; axis < 3; ++axis)
    for (double sign : {1.0, -1.0}) ws.cone_planes.push_back({sign * Vector3d::Unit(axis), 1.0});
  ws.cone.set_cube(ws.cone_planes, m, 1.0);
  for (int k = 0; k < m; ++k)
    if (!ws.cone.cut(k)) return 0;
  double omega = 0;
  for (const ConvexPolyhedron::Face& face : ws.cone.faces()) {
    if (face.plane < m) continue;
    const Plane& p = ws.cone_planes[face.plane];
    Vector3d e1, e2;
    detail::plane_frame(p.u, e1, e2);
    ws.polygon.clear();
    for (int v : ws.cone.loop().subspan(face.begin, face.size)) {
      const Vector3d x = ws.cone.position(v) - p.u;
      ws.polygon.emplace_back(x.dot(e1), x.dot(e2));
    }
    omega += detail::polygon_solid_angle(ws.polygon, 1.0);
  }
  return omega;
}

// P ∩ cube, cut down from the cube by the cutting planes; false if empty.
bool clip_cell(Workspace& ws) {
  const int m = static_cast<int>(ws.planes.size());
  for (int axis = 0; axis < 3; ++axis)
    for (double sign : {1.0, -1.0}) ws.planes.push_back({sign * Vector3d::Unit(axis), kCube});
  ws.cell.set_cube(ws.planes, m, kCube);
  for (int k = 0; k < m; ++k)
    if (!ws.cell.cut(k)) return false;
  return true;
}

// Signed distance from p's foot point d_p u_p, within p's plane, of the line where p meets plane
// q, positive on the side where u_q·x <= d_q; NaN if the planes are parallel. For x = d_p u_p + y
// (y ⊥ u_p) the line is u_q·y = d_q - c d_p, c = u_p·u_q. With σ = sign c and w = u_q - σ u_p
// (small when the planes are nearly parallel), u_q·y = w·y and c = σ(1 - |w|²/2), so
//   offset = ((d_q - σ d_p) + σ d_p |w|²/2) / |w - (w·u_p) u_p|,
// which is free of cancellation and as small as the plane offsets when both are.
double line_offset(const Plane& p, const Plane& q) {
  const double sigma = p.u.dot(q.u) >= 0 ? 1.0 : -1.0;
  const Vector3d w = q.u - sigma * p.u;
  const double len = (w - w.dot(p.u) * p.u).norm();
  if (len == 0) return std::numeric_limits<double>::quiet_NaN();
  return ((q.d - sigma * p.d) + sigma * p.d * w.squaredNorm() / 2) / len;
}

// The integrals over G = face ∩ B of a face on plane p (in p's disk, of radius r = √(1 - d²));
// for a cell inside the ball, G is the face, and no solid angle is needed.
// The face's vertices go to plane coordinates centred at the foot point d u; each edge's line
// offset comes from the plane it shares with the neighbouring face, accurate also when the line
// passes within rounding of the foot point.
DiskIntegrals facet_integrals(const Plane& p, std::span<const Plane> planes, const ConvexPolyhedron& cell,
                              const ConvexPolyhedron::Face& face, bool inside, Workspace& ws) {
  Vector3d e1, e2;
  detail::plane_frame(p.u, e1, e2);
  const Vector3d foot = p.d * p.u;
  ws.polygon.clear();
  ws.offset.clear();
  const std::span<const int> loop = cell.loop().subspan(face.begin, face.size);
  for (int i = 0; i < face.size; ++i) {
    const Vector3d x = cell.position(loop[i]) - foot;
    ws.polygon.emplace_back(x.dot(e1), x.dot(e2));
    const int q = cell.edge_plane(loop[i], loop[i + 1 == face.size ? 0 : i + 1], face.plane);
    ws.offset.push_back(q >= 0 ? line_offset(p, planes[q]) : std::numeric_limits<double>::quiet_NaN());
  }
  if (inside) return detail::polygon_integrals(ws.polygon, ws.offset);
  return detail::clipped_disk_integrals(ws.polygon, ws.offset, std::sqrt((1 - p.d) * (1 + p.d)), std::abs(p.d));
}

}  // namespace

// K = P ∩ B has boundary ∂K = ∪_i G_i ∪ S, the planar facets G_i (on u_i·x = d_i, outer normal
// u_i) and the spherical face S = ∂B ∩ P (outer normal x). With A_i = area(G_i), J_i = ∫_{G_i} |y|²
// dA about the foot point d_i u_i (so |x|² = d_i² + |y|² on G_i) and Ω_i the solid angle of G_i
// seen from the origin:
//  - sphere area, by following each ray from the origin: the point ω of the unit sphere is in P iff
//    the ray starts in P, corrected by -1 for each facet the segment (0, ω] leaves P through
//    (d_i > 0) and +1 for each it enters through (d_i < 0); planes through the origin are never
//    crossed. The ray starts in P for all ω if 0 is inside P, for none if 0 is outside, and for
//    the directions of the tangent cone T if 0 is on planes of P; integrating over ω,
//      area(S) = Ω(T) - Σ_{d_i != 0} sign(d_i) Ω_i,   Ω(T) = 4π [0 ∈ P] when no d_i = 0;
//  - volume, by the divergence theorem with div x = 3 (x·n = d_i on G_i, 1 on S):
//      vol(K) = (Σ_i d_i A_i + area(S)) / 3;
//  - sphere moment, from ∮_{∂K} n dA = 0:  ∫_S x dA = -Σ_i u_i A_i;
//  - centroid, by the gradient theorem ∫_K ∇(|x|²/2) dV = ∮_{∂K} (|x|²/2) n dA:
//      ∫_K x dV = (Σ_i u_i (d_i² A_i + J_i) + ∫_S x dA) / 2 = Σ_i u_i (J_i - r_i² A_i) / 2,
//    with r_i² = 1 - d_i².
// The facets G_i are the faces of P ∩ cube (cube ⊃ B) cut by their planes' disks.
void ball_cell(std::span<const HalfSpace> halfspaces, BallCell& cell) {
  check_finite(halfspaces);
  cell.volume = 0;
  cell.centroid.setZero();
  cell.sphere_area = 0;
  cell.sphere_moment.setZero();
  cell.facets.clear();

  thread_local Workspace ws;
  bool origin_inside, origin_on_plane;
  if (!cutting_planes(halfspaces, ws, origin_inside, origin_on_plane)) return;
  const int m = static_cast<int>(ws.input.size());
  if (!clip_cell(ws)) return;

  // A cell whose vertices are all inside the ball (most cells of a fine diagram) is K itself:
  // no spherical face, no solid angles.
  const bool inside = ws.cell.inside_unit_ball();
  double planar_flux = 0;  // Σ d_i A_i
  double sphere_area = inside || !origin_inside ? 0 : origin_on_plane ? tangent_cone_solid_angle(ws) : 4 * kPi;
  Vector3d moment = Vector3d::Zero();
  for (const ConvexPolyhedron::Face& face : ws.cell.faces()) {
    if (face.plane >= m) continue;
    const Plane& p = ws.planes[face.plane];
    const DiskIntegrals g = facet_integrals(p, ws.planes, ws.cell, face, inside, ws);
    planar_flux += p.d * g.area;
    if (p.d != 0 && !inside) sphere_area -= std::copysign(g.solid_angle, p.d);
    moment += p.u * ((g.polar_moment - (1 - p.d) * (1 + p.d) * g.area) / 2);
    cell.sphere_moment -= p.u * g.area;
    if (g.area > 0) cell.facets.push_back({halfspaces[ws.input[face.plane]].id, g.area});
  }
  cell.sphere_area = sphere_area;
  cell.volume = (planar_flux + sphere_area) / 3;
  if (cell.volume > 0) cell.centroid = moment / cell.volume;
}

BallCell ball_cell(std::span<const HalfSpace> halfspaces) {
  BallCell cell;
  ball_cell(halfspaces, cell);
  return cell;
}

}  // namespace ballmap
