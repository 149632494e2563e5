// SPDX-License-Identifier: GPL-3.0-or-later
// Multipatch: tensor-product volumes with their topology (G+Smo's box sides, interfaces with
// direction map and orientation, boundary sides), found by matching coincident side control nets.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "ballmap/core/tensor_volume.h"

namespace ballmap {

// The six sides of a patch, numbered as G+Smo's boundary::side: side s fixes parametric
// direction (s-1)/2 at its start (s odd) or its end (s even).
enum class Side : int { west = 1, east = 2, south = 3, north = 4, front = 5, back = 6 };
inline int side_direction(Side s) { return (static_cast<int>(s) - 1) / 2; }
inline bool side_at_end(Side s) { return (static_cast<int>(s) - 1) % 2 != 0; }
inline Side make_side(int direction, bool at_end) { return static_cast<Side>(2 * direction + 1 + (at_end ? 1 : 0)); }
std::string side_name(Side s);  // "west (u=0)" etc.

// A parameter point (u, v, w) of patch `patch`.
struct PatchPoint {
  int patch = 0;
  Eigen::Vector3d uvw = Eigen::Vector3d::Zero();
};

struct PatchSide {
  int patch = 0;  // zero-based index into Multipatch::patches
  Side side = Side::west;
  bool operator==(const PatchSide&) const = default;
};

// As G+Smo's boundaryInterface: direction d of first.patch corresponds to direction
// direction_map[d] of second.patch, with the same orientation (parameter increasing along both)
// iff same_orientation[d]. For the normal direction, direction_map maps first's normal to second's
// and same_orientation is (side_at_end(first) == side_at_end(second)).
struct Interface {
  PatchSide first, second;
  std::array<int, 3> direction_map{0, 1, 2};
  std::array<bool, 3> same_orientation{true, true, true};
};

struct Multipatch {
  std::vector<TensorVolume> patches;
  std::vector<Interface> interfaces;  // first before second in (patch, side) order, sorted by first
  std::vector<PatchSide> boundary;    // sorted by patch, then side
};

// Builds the topology of `patches`: two sides form an interface when, under one of the eight
// orientations of a square, their knot vectors agree and every control point of one equals the
// corresponding one of the other within `tol` (0: bit for bit); the sides in no interface form
// the boundary. Throws std::invalid_argument naming the sides if two sides share their four
// corner points within tol but not their whole control nets (a non-conforming interface), or if a
// side matches more than one other side.
Multipatch build_multipatch(std::vector<TensorVolume> patches, double tol = 0);

// Elements over all patches: the product of each patch's non-empty knot spans per direction.
int element_count(const Multipatch& mp);

// Index into patch.control of the control point at position (a, b) of the side's net, where a
// runs along the side's first tangential direction and b along its second (in increasing order
// of direction: a side fixing u has tangential directions v, w).
int side_control_index(const TensorVolume& patch, Side side, int a, int b);

}  // namespace ballmap
