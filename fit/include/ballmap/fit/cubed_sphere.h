// SPDX-License-Identifier: GPL-3.0-or-later
// Spline layouts of the unit ball: the seven-patch cubed sphere (inner cube and six shells, C0
// across 18 interfaces) and the single patch whose Jacobian vanishes on the cube's 12 edges.
#pragma once

#include <array>
#include <vector>

#include "ballmap/core/multipatch.h"

namespace ballmap {

inline constexpr int kCubedSpherePatches = 7;

// The exact seven-patch map at (u,v,w) in [0,1]³. Patch 0 is the inner cube [-a,a]³,
// x = a(2u-1, 2v-1, 2w-1). Patch 1 + 2k + (σ < 0) is the shell over the cube face x_k = σa
// (k = 0,1,2; σ = ±1): x = (1-w)·C(u,v) + w·S(u,v) with C the cube face point and S the
// equiangular projection of the face onto the unit sphere; its tangential axes are (k+1, k+2)
// for σ = +1 and (k+2, k+1) for σ = -1 (mod 3), so det J > 0. w = 1 (side back) is the sphere.
// Throws std::invalid_argument unless 0 <= patch < 7 and 0 < a < 1/√3 (cube inside the ball).
Eigen::Vector3d cubed_sphere_map(int patch, const Eigen::Vector3d& uvw, double a = 0.5);

// The seven patches as degree-p B-spline volumes with `elements` uniform elements per direction,
// interpolating cubed_sphere_map at the Greville points, with the control points of coincident
// sides made bit-identical; topology from build_multipatch (18 interfaces, the 6 shells' back
// sides as boundary). Throws std::invalid_argument on degree < 1 or elements < 1.
Multipatch cubed_sphere_ball(int degree, int elements, double a = 0.5);

// The knot lines of a seven-patch layout that keep it conforming: the breakpoints along each cube
// axis j (patch 0's direction j and every shell direction that runs along axis j: all of them
// increase with x_j, see cubed_sphere_axis) and along the shells' radial direction w. Each list
// is strictly increasing from 0 to 1.
struct CubedSphereKnots {
  std::array<std::vector<double>, 3> axes;
  std::vector<double> radial;
  static CubedSphereKnots uniform(int elements);
  int intervals() const;  // the most intervals of any of the four lists
};
// The cube axis that direction d (0, 1, 2) of patch `patch` runs along, or -1 for a shell's w.
int cubed_sphere_axis(int patch, int d);
// cubed_sphere_ball with these knot lines (uniform(n) gives cubed_sphere_ball(degree, n)). Throws
// std::invalid_argument on degree < 1 or a list that is not strictly increasing from 0 to 1.
Multipatch cubed_sphere_ball(int degree, const CubedSphereKnots& knots, double a = 0.5);

// The exact single-patch map of [0,1]³ onto the ball: with X = 2u-1 etc.,
// x = X·sqrt(1 - Y²/2 - Z²/2 + Y²Z²/3) and cyclically (a smooth bijection of the cube onto the
// ball that maps the faces onto the sphere, so det J = 0 on the 12 cube edges).
Eigen::Vector3d single_patch_ball_map(const Eigen::Vector3d& uvw);

// single_patch_ball_map interpolated at the Greville points: one patch, six boundary sides.
Multipatch single_patch_ball(int degree, int elements);

// The singularity of a single-patch layout: max |det J| over `samples` points on each of the 12
// edges of the parameter cube, relative to the mean det J (volume / parameter volume). It is 0
// for the exact map; a spline approximation has it small but not 0, and det J may be negative
// next to the edges.
double edge_jacobian_ratio(const TensorVolume& V, int samples = 32);

}  // namespace ballmap
