// SPDX-License-Identifier: GPL-3.0-or-later
// Flip repair of a ball map: finds the inverted tets and folded sphere triangles and removes them
// by local untangling on growing rings, then merged and larger regions; certifies exactly.
#pragma once

#include <vector>

#include "ballmap/core/distortion.h"
#include "ballmap/core/tet_mesh.h"

namespace ballmap {

struct FlipRepairOptions {
  double delta = 1e-3;            // bad tet: signed volume <= delta * target volume (0 for a tet
                                  // with all four vertices on the sphere: det_floors() in detection.h)
  int initial_rings = 2;          // first region: the k-ring around a cluster, k = initial_rings
  int max_rings = 6;              // grown one ring at a time up to this
  int max_merge_rounds = 3;       // then rings doubled (max_rings 2^r) with merged clusters, r = 1..
  double theta = 0.8;             // energy: volume term weight (1 - theta: shape term). 0.8, not
                                  // Garanzha et al.'s 0.5: the repaired regions then end with less
                                  // volume distortion than before (bench/RESULTS.md)
  // Tets and triangles evaluated by the untangling (UntanglingEnergy::work) in the whole repair,
  // for a mesh of up to 10⁵ tets; a larger mesh gets work_limit · #T / 10⁵ (its clusters of defects
  // are larger, and so is the work per tet of their regions). What is left when it runs out is
  // reported.
  long work_limit = 1'000'000'000;
};

struct FlipRepairReport {
  int inverted_before = 0, inverted_after = 0;  // tets with orient3d <= 0 (exact)
  int folded_before = 0, folded_after = 0;      // boundary triangles with orient3d(0, a, b, c) <= 0 (exact)
  int bad_before = 0, bad_after = 0;            // tets with signed volume <= det floor * target
  int outside_ball_after = 0;                   // vertices with |x| > 1, boundary ones farther than 1e-12 from it
  int clusters = 0;                             // initial defect clusters
  int regions_solved = 0;                       // regions whose repair was accepted
  int unresolved_clusters = 0;                  // (merged) clusters whose region was never certified
  int max_rings_used = 0;                       // largest ring count tried (#V: the whole mesh)
  int free_vertices = 0;                        // vertices freed in the accepted regions
  int vertices_moved = 0;                       // vertices whose position changed
  long work = 0;                                // tets and triangles evaluated by the untangling
  double seconds = 0;
  std::vector<int> freed;                       // sorted: the free vertices of the accepted regions
  std::vector<int> remaining_tets;              // sorted: tets still inverted or bad
  std::vector<int> remaining_faces;             // sorted: boundary triangles still folded
  DistributionStats volume_before, volume_after;  // log(volume / target) over the tets of the accepted
                                                  // regions (before: their positive tets only)
};

// Removes the inverted tets and folded boundary triangles of a ball map in place.
// source: the normalized source mesh (volume 4π/3), positively oriented; its tets give the
// reference shapes. ball: #V by 3 image of source.V, modified only at vertices of accepted
// repair regions. boundary_vertices: the vertices that must stay on the unit sphere (free ones
// move on it and end at unit norm to 1e-12). A map without bad tets and folds is returned
// bit for bit unchanged.
// Repair: defects sharing vertices form clusters; each cluster frees the vertices within k rings
// (k = initial_rings .. max_rings, one at a time), holds ring k + 1 fixed and minimizes the
// untangling energy (untangling_energy.h) with Ceres (untangle_solver.h). Clusters whose free
// vertices reach each other's defects are merged into one region; regions are solved one after
// the other in the order of their smallest vertex, each from the current positions. A region is
// kept only when all its tets are good and positively oriented, all its triangles unfolded
// (exact predicates) and its vertices in the ball; otherwise it is restored and retried at the
// next ring count: max_rings 2^r for r = 1 .. max_merge_rounds (where more clusters merge), then
// the whole mesh. What is left is reported (remaining_tets, remaining_faces); the *_after counts
// are exact. Deterministic: the limit is on counted work, not time.
// Throws std::invalid_argument if ball has another row count than source.V, a boundary vertex
// index is out of range, delta < 0, or a source tet has non-positive volume.
FlipRepairReport repair_flips(const TetMesh& source, RowMatrixX3d& ball, const std::vector<int>& boundary_vertices,
                              const FlipRepairOptions& options = {});

}  // namespace ballmap
