// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/flipfix/flip_repair.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iterator>
#include <numbers>
#include <stdexcept>
#include <string>

#include "ballmap/core/boundary.h"
#include "ballmap/core/geometry.h"
#include "ballmap/core/orientation.h"
#include "ballmap/core/topology.h"
#include "ballmap/flipfix/clustering.h"
#include "ballmap/flipfix/detection.h"
#include "ballmap/flipfix/region.h"
#include "ballmap/flipfix/untangle_solver.h"

namespace ballmap {

namespace {

constexpr double kSphereTolerance = 1e-12;

std::vector<char> sphere_flags(int num_vertices, const std::vector<int>& boundary_vertices) {
  std::vector<char> on_sphere(num_vertices, 0);
  for (int v : boundary_vertices) {
    if (v < 0 || v >= num_vertices)
      throw std::invalid_argument("repair_flips: boundary vertex " + std::to_string(v) + " is not a vertex index (#V = " +
                                  std::to_string(num_vertices) + ")");
    on_sphere[v] = 1;
  }
  return on_sphere;
}

// The ring counts tried in turn: initial_rings .. max_rings one at a time, then max_rings 2^r for
// r = 1 .. max_merge_rounds, then the whole mesh (#V rings).
std::vector<int> ring_schedule(const FlipRepairOptions& options, int num_vertices) {
  std::vector<int> rings;
  for (int k = options.initial_rings; k <= std::max(options.initial_rings, options.max_rings); ++k) rings.push_back(k);
  for (int r = 1; r <= options.max_merge_rounds; ++r) rings.push_back(std::max(options.max_rings, 1) << r);
  rings.push_back(num_vertices);
  return rings;
}

// FlipRepairOptions::work_limit scaled to the mesh: as given up to kWorkLimitTets tets, in
// proportion above.
constexpr long kWorkLimitTets = 100'000;
long scaled_work_limit(long work_limit, long num_tets) {
  if (num_tets <= kWorkLimitTets) return work_limit;
  return static_cast<long>(static_cast<double>(work_limit) * static_cast<double>(num_tets) / kWorkLimitTets);
}

bool in_ball(const Eigen::Vector3d& x, bool on_sphere) {
  return on_sphere ? std::abs(x.norm() - 1) <= kSphereTolerance : x.squaredNorm() <= 1;
}

Eigen::Vector3d row(const RowMatrixX3d& X, int v) { return X.row(v).transpose(); }

// The region is repaired at the positions of ball: all its tets positively oriented (exactly)
// and not bad, its boundary triangles unfolded (exactly), its free vertices in the ball.
bool region_certified(const RegionGeometry& g, const RowMatrixX4i& T, const RowMatrixX3i& F,
                      const Eigen::VectorXd& target, const Eigen::VectorXd& floor, const RowMatrixX3d& ball) {
  for (int i = 0; i < g.num_free; ++i)
    if (!in_ball(row(ball, g.vertex[i]), g.on_sphere[i])) return false;
  for (int t : g.tet_index) {
    const Eigen::Vector3d a = row(ball, T(t, 0)), b = row(ball, T(t, 1)), c = row(ball, T(t, 2)), d = row(ball, T(t, 3));
    if (orient3d(a, b, c, d) <= 0 || signed_volume(a, b, c, d) <= floor[t] * target[t]) return false;
  }
  for (int f : g.face_index)
    if (orient3d(Eigen::Vector3d::Zero(), row(ball, F(f, 0)), row(ball, F(f, 1)), row(ball, F(f, 2))) <= 0) return false;
  return true;
}

// Everything one region's repair reads, shared by all regions.
struct RepairContext {
  const TetMesh& source;
  const FlipRepairOptions& options;
  long work_limit;
  Eigen::VectorXd target;
  double reference_scale;
  std::vector<char> on_sphere;
  Eigen::VectorXd det_floor;
  RowMatrixX3i F;
  VertexGraph graph;
  VertexTets tet_incidence, face_incidence;
};

// What became of one region: already good at the current positions (an earlier region repaired
// its defects; nothing moves), repaired, or failed (restored).
enum class RegionOutcome { kAlreadyGood, kRepaired, kFailed };

// Untangles one region of ball in place and keeps the result if certified; otherwise restores it.
// work: the repair's work so far, which the untangling adds to.
RegionOutcome repair_region(const RepairContext& ctx, const RingRegion& region, long& work, RowMatrixX3d& ball,
                            std::vector<char>& freed, std::vector<char>& repaired_tet) {
  const RegionGeometry g = region_geometry(ctx.source, ctx.reference_scale, ctx.target, ctx.det_floor, ball, ctx.on_sphere, region,
                                           ctx.tet_incidence, ctx.F, ctx.face_incidence);
  if (region_certified(g, ctx.source.T, ctx.F, ctx.target, ctx.det_floor, ball)) return RegionOutcome::kAlreadyGood;
  std::vector<double> x(3 * g.num_free);
  for (int i = 0; i < g.num_free; ++i)
    for (int k = 0; k < 3; ++k) x[3 * i + k] = ball(g.vertex[i], k);
  const std::vector<double> before = x;
  UntangleOptions options;
  options.theta = ctx.options.theta;
  options.work_limit = ctx.work_limit - work;
  work += untangle(g, x, options).work;
  auto write = [&](const std::vector<double>& p) {
    for (int i = 0; i < g.num_free; ++i)
      for (int k = 0; k < 3; ++k) ball(g.vertex[i], k) = p[3 * i + k];
  };
  write(x);
  if (!region_certified(g, ctx.source.T, ctx.F, ctx.target, ctx.det_floor, ball)) {
    write(before);
    return RegionOutcome::kFailed;
  }
  for (int i = 0; i < g.num_free; ++i) freed[g.vertex[i]] = 1;
  for (int t : g.tet_index) repaired_tet[t] = 1;
  return RegionOutcome::kRepaired;
}

// Statistics of log(volume / target) over the flagged tets of X that are positively oriented.
DistributionStats flagged_log_volume_stats(const TetMesh& source, const RowMatrixX3d& X, const Eigen::VectorXd& target,
                                           const std::vector<char>& flagged) {
  const Eigen::VectorXd ratio = log_volume_ratios(source, target, X);
  std::vector<double> values;
  for (int t = 0; t < ratio.size(); ++t)
    if (flagged[t] && !std::isnan(ratio[t])) values.push_back(ratio[t]);
  return describe(std::move(values));
}

// The exact verdict on ball, and what is left.
void final_verdict(const RepairContext& ctx, const RowMatrixX3d& ball, FlipRepairReport& report) {
  const std::vector<int> bad = bad_tets(ctx.source.T, ball, ctx.target, ctx.det_floor);
  const std::vector<int> inverted = inverted_tets(ctx.source.T, ball);
  report.remaining_faces = folded_faces(ctx.F, ball);
  report.bad_after = static_cast<int>(bad.size());
  report.inverted_after = static_cast<int>(inverted.size());
  report.folded_after = static_cast<int>(report.remaining_faces.size());
  std::set_union(bad.begin(), bad.end(), inverted.begin(), inverted.end(), std::back_inserter(report.remaining_tets));
  report.outside_ball_after = 0;
  for (int v = 0; v < ball.rows(); ++v) report.outside_ball_after += !in_ball(row(ball, v), ctx.on_sphere[v]);
}

}  // namespace

FlipRepairReport repair_flips(const TetMesh& source, RowMatrixX3d& ball, const std::vector<int>& boundary_vertices,
                              const FlipRepairOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const int nv = source.num_vertices();
  if (ball.rows() != nv)
    throw std::invalid_argument("repair_flips: the ball image has " + std::to_string(ball.rows()) +
                                " rows, the source mesh " + std::to_string(nv) + " vertices");
  if (!(options.delta >= 0)) throw std::invalid_argument("repair_flips: delta must be >= 0");
  RepairContext ctx{source, options, scaled_work_limit(options.work_limit, source.num_tets()), target_volumes(source), 0, sphere_flags(nv, boundary_vertices), {},
                    boundary_faces(source.T), {}, {}, {}};
  ctx.det_floor = det_floors(source.T, ctx.on_sphere, options.delta);
  ctx.reference_scale = std::cbrt((4.0 * std::numbers::pi / 3.0) / total_volume(source));

  FlipRepairReport report;
  const std::vector<int> bad = bad_tets(source.T, ball, ctx.target, ctx.det_floor);
  const std::vector<int> folded = folded_faces(ctx.F, ball);
  report.bad_before = static_cast<int>(bad.size());
  report.folded_before = static_cast<int>(folded.size());
  report.inverted_before = static_cast<int>(inverted_tets(source.T, ball).size());
  if (!bad.empty() || !folded.empty()) {
    const RowMatrixX3d input = ball;
    ctx.graph = vertex_graph(source.T, nv);
    ctx.tet_incidence = vertex_tets(source.T, nv);
    ctx.face_incidence = vertex_faces(ctx.F, nv);
    std::vector<std::vector<int>> pending = defect_clusters(source.T, bad, ctx.F, folded, nv);
    report.clusters = static_cast<int>(pending.size());
    std::vector<char> freed(nv, 0), repaired_tet(source.num_tets(), 0);
    for (int rings : ring_schedule(options, nv)) {
      if (pending.empty() || report.work >= ctx.work_limit) break;
      report.max_rings_used = rings;
      std::vector<std::vector<int>> failed;
      bool failed_region_can_grow = false;
      for (SeededRegion& r : merged_regions(ctx.graph, pending, rings, nv)) {
        const RegionOutcome outcome = report.work < ctx.work_limit
                                          ? repair_region(ctx, r.region, report.work, ball, freed, repaired_tet)
                                          : RegionOutcome::kFailed;
        report.regions_solved += outcome == RegionOutcome::kRepaired;
        if (outcome != RegionOutcome::kFailed) continue;
        failed_region_can_grow |= !r.region.fixed.empty();
        failed.push_back(std::move(r.seeds));
      }
      pending = std::move(failed);
      if (!failed_region_can_grow) break;  // every failed region already spans its whole component
    }
    report.unresolved_clusters = static_cast<int>(pending.size());
    for (int v = 0; v < nv; ++v)
      if (freed[v]) report.freed.push_back(v);
    report.free_vertices = static_cast<int>(report.freed.size());
    for (int v = 0; v < nv; ++v) report.vertices_moved += (ball.row(v).array() != input.row(v).array()).any();
    report.volume_before = flagged_log_volume_stats(source, input, ctx.target, repaired_tet);
    report.volume_after = flagged_log_volume_stats(source, ball, ctx.target, repaired_tet);
  }
  final_verdict(ctx, ball, report);
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

}  // namespace ballmap
