// SPDX-License-Identifier: GPL-3.0-or-later
// Tetrahedralization of an implicit solid {x : f(x) < 0} with CGAL Mesh_3; the
// project's own example shapes (examples/) are made with it.
#pragma once

#include <functional>

#include <Eigen/Core>

#include "ballmap/core/tet_mesh.h"

namespace ballmap {

struct ImplicitShape {
  std::function<double(const Eigen::Vector3d&)> f;  // negative inside, positive outside
  Eigen::Vector3d center = Eigen::Vector3d::Zero(); // a point inside the solid
  double bounding_radius = 1;                        // the solid lies in the ball (center, radius)
};

struct ImplicitMeshingOptions {
  double size = 0.1;            // target mean edge length, model units (sets Mesh_3's facet and cell size)
  // Optional graded size: the target mean edge length at a point, model units, in place of `size`
  // (which is then not used). It should vary slowly (by well under 1 per unit of distance) for
  // well-shaped tets. Meshing throws std::invalid_argument where it is not positive and finite.
  std::function<double(const Eigen::Vector3d&)> size_field;
  double facet_distance = 0;    // surface approximation bound; 0: a tenth of the (local) size
  double facet_angle = 25;      // degrees, Mesh_3 facet angle bound
  double radius_edge_ratio = 3; // Mesh_3 cell shape bound
  bool optimize = true;         // run ODT, Lloyd-free; then perturb and exude slivers
};

// Returns a positively oriented tet mesh of the solid, deterministic for given options.
// Throws std::invalid_argument on non-positive sizes, std::runtime_error if Mesh_3 yields no tets.
TetMesh mesh_implicit(const ImplicitShape& shape, const ImplicitMeshingOptions& options);

}  // namespace ballmap
