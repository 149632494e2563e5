// SPDX-License-Identifier: GPL-3.0-or-later
// The project's own example solids, implicit shapes meshed with CGAL Mesh_3: they
// drive the demo and the self-contained tests, with no dependency on outside data.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "ballmap/core/tet_mesh.h"
#include "ballmap/io/implicit_mesher.h"

namespace ballmap {

// Names accepted by make_example(): "ball", "ellipsoid", "peanut", "starfish", and the stress shapes
// with thin parts "arms4", "arms8", "arms16", "arms32", "tool", "hand".
std::vector<std::string> example_names();

// The implicit description of an example; throws InputError naming the valid names.
ImplicitShape example_shape(const std::string& name);

// A thin part of a stress shape, in the shape's coordinates: around the segment from `root`, where
// its axis leaves the rest of the solid (the body's unblended surface), to `tip`, the part's farthest
// point along that axis, the solid is a cylinder of `radius` (capped by a half ball, or tapering to a
// point over its last few radii). Its aspect ratio is |tip - root| / radius: the length from the
// body's surface to the tip over the radius.
struct ThinPart {
  Eigen::Vector3d root, tip;
  double radius = 0;
  double aspect_ratio() const { return (tip - root).norm() / radius; }
};

// The thin parts of a stress shape (the arms of "armsN", whose aspect ratio is N; the shaft of "tool",
// 30; the fingers and thumb of "hand", 5–11); empty for the other examples. Throws InputError for an
// unknown name.
std::vector<ThinPart> example_thin_parts(const std::string& name);

// Meshes the example with target edge length `size` (0: the shape's default size). On the stress
// shapes `size` is the edge length in their thinnest part: the mesh is graded, every thin part gets
// edges in proportion to its radius and the body up to a few times longer ones.
TetMesh make_example(const std::string& name, double size = 0);

}  // namespace ballmap
