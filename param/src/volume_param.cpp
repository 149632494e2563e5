// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/param/volume_param.h"

#include <chrono>

#include "ballmap/core/boundary.h"
#include "ballmap/core/geometry.h"

namespace ballmap {

namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Alg. 4: u ↦ centroid of W_u ∩ D³ for interior vertices; on the boundary, the normalized
// centroid of W_u ∩ S² keeps the image a triangulation of the ball. A boundary cell that
// misses the sphere (possible only far from convergence) falls back to its radially
// projected centroid; the count is reported.
RowMatrixX3d place_vertices(const OmtResult& omt, const std::vector<int>& boundary_vertices, int& off_sphere) {
  RowMatrixX3d X = omt.centroids;
  off_sphere = 0;
  for (int v : boundary_vertices) {
    if (omt.sphere_areas[v] > 0) {
      X.row(v) = omt.sphere_centroids.row(v);
    } else {
      ++off_sphere;
      X.row(v) = X.row(v).normalized();
    }
  }
  return X;
}

}  // namespace

BallMapResult volume_preserving_map(const TetMesh& mesh, const BallMapOptions& options,
                                    const BallMapProgress& progress) {
  const auto start = std::chrono::steady_clock::now();
  auto report = [&](const std::string& stage, int iteration, double residual) {
    if (progress) progress(stage, iteration, residual, seconds_since(start));
  };
  BallMapResult r;
  r.source = normalized(mesh, &r.normalization);

  const BoundarySurface boundary = boundary_surface(r.source, boundary_faces(r.source.T));
  r.boundary_vertices = boundary.tet_vertex;
  r.sphere = sphere_map(boundary.surface, options.sphere);
  report("sphere_map", r.sphere.iterations, r.sphere.harmonic_energy);

  r.harmonic = harmonic_map(r.source, r.boundary_vertices, r.sphere.X);
  report("harmonic_map", 0, r.harmonic.inverted_tets);

  r.masses = vertex_masses(r.source);  // eq. 28; sums to 4π/3 after normalization
  const std::size_t coincident = coincident_points(r.harmonic.X).size();
  if (coincident > 0) {
    // Harmonic images equal in double precision (a squeezed part) are no OMT sites: the map
    // stops at the harmonic image, unconverged, each repeated point counted as an empty cell.
    r.omt.empty_cells = static_cast<int>(coincident);
    r.omt.max_rel_error = 1;
    r.ball = r.harmonic.X;
    r.seconds = seconds_since(start);
    return r;
  }
  r.omt = semi_discrete_omt(r.harmonic.X, r.masses, options.omt, [&](const OmtIteration& it) {
    report("omt", it.iteration, it.max_rel_error);
  });

  const auto map_start = std::chrono::steady_clock::now();
  r.ball = place_vertices(r.omt, r.boundary_vertices, r.boundary_off_sphere_cells);
  r.map_seconds = seconds_since(map_start);
  r.seconds = seconds_since(start);
  report("map", 0, 0);
  return r;
}

}  // namespace ballmap
