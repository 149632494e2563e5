// SPDX-License-Identifier: GPL-3.0-or-later
// Repair regions: the k-ring of vertices around a cluster (free) and the ring after it (held
// fixed), the merging of clusters that reach each other's defects, and the local geometry.
#pragma once

#include <array>
#include <vector>

#include <Eigen/Core>

#include "ballmap/core/boundary.h"
#include "ballmap/core/tet_mesh.h"
#include "ballmap/core/topology.h"
#include "ballmap/flipfix/clustering.h"

namespace ballmap {

// Vertices at graph distance <= rings from the seeds (free) and at distance rings + 1
// (fixed): both sorted. With rings >= #V the free set is the seeds' whole component.
struct RingRegion {
  std::vector<int> free;
  std::vector<int> fixed;
};
RingRegion ring_region(const VertexGraph& graph, const std::vector<int>& seeds, int rings);

// Merges the clusters whose rings-regions reach each other's defects (the free set of one
// contains seed vertices of another): such clusters can only be repaired together. The merged
// regions may still overlap; solved one after the other, each reads the current positions.
// clusters: sorted seed vertex lists. Returns the merged seed lists (sorted, ordered by their
// smallest vertex) with their regions.
struct SeededRegion {
  std::vector<int> seeds;
  RingRegion region;
};
std::vector<SeededRegion> merged_regions(const VertexGraph& graph, const std::vector<std::vector<int>>& clusters,
                                         int rings, int num_vertices);

// The data of one local untangling problem. Local vertex i < num_free is free (parameters
// 3i..3i+2), local vertex num_free + k is fixed at fixed.row(k).
struct RegionGeometry {
  int num_free = 0;
  std::vector<int> vertex;                       // local -> mesh vertex: the free, then the fixed
  std::vector<char> on_sphere;                   // num_free: a free vertex that moves on the unit sphere
  RowMatrixX3d fixed;                            // positions of the fixed vertices
  std::vector<std::array<int, 4>> tets;          // local vertices of the tets with a free vertex
  std::vector<int> tet_index;                    // their mesh tet indices, increasing
  std::vector<Eigen::Matrix<double, 4, 3>> jacobian_operator;  // J = [x0 x1 x2 x3] * G (3x4 * 4x3)
  std::vector<double> target_volume;             // per region tet
  std::vector<double> det_floor;                 // per region tet: good when det J > det_floor (det_floors())
  std::vector<std::array<int, 3>> faces;         // local vertices of the boundary triangles with a free vertex
  std::vector<int> face_index;                   // their rows of F, increasing
  double face_det_scale = 1;  // target of det(a, b, c): its mean |det| over the region's triangles in the input
  double face_weight = 0;     // weight of each triangle's barrier: the mean target volume of the region's tets
};

// Builds the local problem of region. source: the normalized source mesh (its tets give the
// reference shapes, scaled by reference_scale so that their volumes are target_volume);
// det_floor: #T (det_floors() in detection.h);
// ball: the current image; on_sphere: #V flags; incidence: vertex_tets of source.T;
// F: the boundary triangles; face_incidence: the triangles of each vertex (vertex_faces in core/topology.h).
RegionGeometry region_geometry(const TetMesh& source, double reference_scale, const Eigen::VectorXd& target_volume,
                               const Eigen::VectorXd& det_floor, const RowMatrixX3d& ball, const std::vector<char>& on_sphere, const RingRegion& region,
                               const VertexTets& incidence, const RowMatrixX3i& F, const VertexTets& face_incidence);

}  // namespace ballmap
