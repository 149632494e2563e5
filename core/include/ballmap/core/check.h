// SPDX-License-Identifier: GPL-3.0-or-later
// Input checks: a mesh the method accepts is a topological ball (connected, manifold,
// one sphere-like boundary, V-E+F-T = 1) of positively oriented, non-degenerate tets.
#pragma once

#include <string>
#include <vector>

#include "ballmap/core/tet_mesh.h"

namespace ballmap {

struct CheckOptions {
  int index_base = 0;  // element numbers in messages start here (1 for 1-based formats)
};

struct CheckResult {
  std::vector<std::string> warnings;  // repairs made: reorientation, dropped vertices
  std::vector<int> kept_vertices;     // new vertex index -> vertex index in the input
  bool reoriented = false;            // all tets were negative and have been flipped
};

// Checks `mesh` and makes the two repairs that are safe: a mesh whose tets are all
// negatively oriented is reoriented, and unreferenced vertices are dropped (both with a
// warning). Any other fault throws InputError(file, fault) naming one offending element,
// numbered from options.index_base. Faults, in the order tested: no tets, non-finite
// coordinate, vertex index out of range, tet repeating a vertex, duplicate tet, zero
// volume (exact), mixed orientation (exact), coincident vertices, disconnected solid,
// triangle in more than two tets, overlapping tets on a shared triangle, non-manifold
// boundary edge, non-manifold vertex (link neither a sphere nor a disk), more than one
// boundary surface, boundary Euler characteristic != 2, solid V-E+F-T != 1.
CheckResult check_mesh(TetMesh& mesh, const std::string& file, const CheckOptions& options = {});

}  // namespace ballmap
