// SPDX-License-Identifier: GPL-3.0-or-later
// Exact geometry of a convex cell (an intersection of half-spaces) cut by the unit ball: volume,
// centroid, area and moment of its spherical face, areas of its planar facets, all in closed form.
#pragma once

#include <span>
#include <vector>

#include <Eigen/Core>

namespace ballmap {

// The closed half-space {x : n·x <= b}. n need not have unit length. id is handed back with the
// facet lying on the plane n·x = b (for a power cell: the index of the neighbouring site).
struct HalfSpace {
  Eigen::Vector3d n;
  double b = 0;
  int id = -1;
};

// A planar facet of P ∩ B: the part of the plane of half-space `id` on the boundary of P, inside B.
struct BallCellFacet {
  int id;
  double area;  // > 0
};

// The intersection K = P ∩ B of a convex cell P with the unit ball B (centre 0, radius 1).
struct BallCell {
  double volume = 0;                                  // vol(K)
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  // ∫_K x dV / vol(K); zero when vol(K) = 0
  double sphere_area = 0;                             // area of ∂B ∩ P, K's spherical face
  Eigen::Vector3d sphere_moment = Eigen::Vector3d::Zero();  // ∫_{∂B ∩ P} x dA
  std::vector<BallCellFacet> facets;  // K's planar facets of positive area, in input order
};

// Volume, centroid, spherical face and planar facet areas of P ∩ B, where P = ∩ halfspaces
// (possibly unbounded; no half-spaces: P = R³) and B is the unit ball at the origin. Used for
// every power cell of the semi-discrete OMT (Su et al. 2016, §3.3 eqs. 17 and 24, §4.3): the
// volume is w_u(h), a facet's area divided by |y_u - y_v| is a Hessian entry, the centroid is
// where vertex u goes (Alg. 4).
//
// Everything is exact up to rounding (closed forms; the ball is never approximated): the
// divergence theorem reduces the volume and the centroid to integrals over the planar facets and
// the spherical face, the spherical face's area is a signed sum of solid angles of the facets
// seen from the origin, and each facet integral (over a convex polygon cut by a disk) is
// evaluated along its boundary by Green's theorem. Degenerate positions are handled: planes
// tangent to the sphere, cell vertices on it, planes through the origin (also several: the
// origin on an edge or at a vertex of P), nearly parallel and coincident planes (of coincident
// equally oriented half-spaces the first one keeps the facet), P ⊇ B and P ∩ B = ∅. A half-space
// with n = 0 is all of space when b >= 0 and empty otherwise.
//
// Accuracy: errors are absolute, ~1e-15 relative to the ball (a sliver's volume is accurate to
// that, not relatively), except that a small cell at the sphere keeps its relative accuracy: a
// cell 10⁻⁴ across (volume ~1e-12) to ~1e-8. Two tolerances: a plane within 1e-13 of the origin is taken through it,
// and a vertex within ~1e-13 of a cutting plane counts as on it, so features thinner than that
// (e.g. a wedge between planes at an angle below ~1e-13) collapse; the volume stays right to
// ~1e-13, their facet areas may not.
//
// Throws std::invalid_argument if some n or b is not finite. Thread-safe; the cost is about
// quadratic in the number of half-spaces (each facet is clipped by the traces of all others).
BallCell ball_cell(std::span<const HalfSpace> halfspaces);

// The same, into `cell`, reusing the capacity of cell.facets (for calling it in a loop).
void ball_cell(std::span<const HalfSpace> halfspaces, BallCell& cell);

}  // namespace ballmap
