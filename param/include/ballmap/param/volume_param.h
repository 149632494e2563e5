// SPDX-License-Identifier: GPL-3.0-or-later
// The volume-preserving map of a tet mesh onto the unit ball (Alg. 4, §4.4): sphere map,
// harmonic map, OMT from the ball to the vertex masses, each vertex to its cell's centroid.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "ballmap/core/normalize.h"
#include "ballmap/core/tet_mesh.h"
#include "ballmap/param/harmonic_map.h"
#include "ballmap/param/omt.h"
#include "ballmap/param/sphere_map.h"

namespace ballmap {

struct BallMapOptions {
  SphereMapOptions sphere;
  OmtOptions omt;
};

struct BallMapResult {
  TetMesh source;                   // the input normalized to volume 4π/3, centred (§4.4)
  Normalization normalization;      // input coordinates -> source coordinates
  std::vector<int> boundary_vertices;
  SphereMapResult sphere;           // Alg. 1, rows match boundary_vertices
  HarmonicMapResult harmonic;       // Alg. 2
  Eigen::VectorXd masses;           // A_u of eq. 28 (sum 4π/3)
  OmtResult omt;                    // Alg. 3 from the harmonic image with masses A
  RowMatrixX3d ball;                // Alg. 4: #V by 3 final positions in the unit ball
  int boundary_off_sphere_cells = 0;  // boundary vertices whose cell missed the sphere (projected radially)
  double map_seconds = 0;           // Alg. 4 composition
  double seconds = 0;               // all stages
};

// Progress of a stage: name ("sphere_map", "harmonic_map", "omt", "map"), iteration,
// residual (stage-specific: OMT's max relative cell error), seconds since the start.
using BallMapProgress = std::function<void(const std::string& stage, int iteration, double residual, double seconds)>;

// Maps a mesh that passed check_mesh() onto the unit ball. Interior vertices go to the
// centroid of their power cell ∩ D³; boundary vertices to the normalized centroid of the
// cell's spherical face W_u ∩ S², so that the boundary stays on the sphere. If the harmonic map
// sends vertices to equal points (in double precision), no OMT is run: ball is the harmonic image,
// omt.converged is false, omt.empty_cells the number of repeated points and omt.volumes empty.
BallMapResult volume_preserving_map(const TetMesh& mesh, const BallMapOptions& options = {},
                                    const BallMapProgress& progress = {});

}  // namespace ballmap
