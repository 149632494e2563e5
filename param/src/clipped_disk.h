// SPDX-License-Identifier: GPL-3.0-or-later
// A convex polygon in a plane cut by the disk where that plane meets the unit ball: area, polar
// moment and solid angle seen from the ball's centre, in closed form (Green's theorem).
#pragma once

#include <span>

#include <Eigen/Core>

namespace ballmap::detail {

// Integrals over G = polygon ∩ {|y| <= r}, for a plane at distance h from the viewpoint (the
// ball's centre), the polygon in plane coordinates centred at the viewpoint's foot point, and
// r² + h² = 1 (the plane's disk in the unit ball).
struct DiskIntegrals {
  double area = 0;          // ∫_G dA
  double polar_moment = 0;  // ∫_G |y|² dA
  double solid_angle = 0;   // solid angle of G seen from the viewpoint, >= 0
};

// G as above for a convex polygon, counter-clockwise, with at least three vertices; it may reach
// far outside the disk (or contain it). edge_offset[k] is the signed distance from the origin of
// the line through polygon[k] and polygon[k+1] (positive when the origin is on the polygon's
// side), or NaN to take it from the two vertices. Given from the line's own data, it keeps the
// solid angle accurate when the line passes within rounding of the origin while its vertices are
// far away (a plane through the viewpoint, h ≈ 0, where the solid angle jumps across that line).
DiskIntegrals clipped_disk_integrals(std::span<const Eigen::Vector2d> polygon, std::span<const double> edge_offset,
                                     double r, double h);

// Area and polar moment of a polygon inside the disk (G = the polygon; solid_angle is left 0, for a
// cell that misses the sphere needs none), edge_offset as above.
DiskIntegrals polygon_integrals(std::span<const Eigen::Vector2d> polygon, std::span<const double> edge_offset);

// Solid angle of a convex polygon (counter-clockwise, in coordinates centred at the foot point)
// lying in a plane at distance h > 0 from the viewpoint.
double polygon_solid_angle(std::span<const Eigen::Vector2d> polygon, double h);

}  // namespace ballmap::detail
