// SPDX-License-Identifier: GPL-3.0-or-later
// The project's own example solids, implicit shapes meshed with CGAL Mesh_3: they
// drive the demo and the self-contained tests, with no dependency on outside data.
#pragma once

#include <string>
#include <vector>

#include "ballmap/core/tet_mesh.h"
#include "ballmap/io/implicit_mesher.h"

namespace ballmap {

// Names accepted by make_example(): "ball", "ellipsoid", "peanut", "starfish" ...
std::vector<std::string> example_names();

// The implicit description of an example; throws InputError naming the valid names.
ImplicitShape example_shape(const std::string& name);

// Meshes the example with target edge length `size` (0: the shape's default size).
TetMesh make_example(const std::string& name, double size = 0);

}  // namespace ballmap
