// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/fit/surface_fit.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "ballmap/fit/boundary_error.h"
#include "ballmap/core/bspline_basis.h"
#include "spline_energy.h"

namespace ballmap {

using namespace detail;

namespace {

// A boundary element off the surface by h/10 (h = cbrt(V_fit / elements)) costs kSurfaceWeight
// times what a boundary control point moved by h/10 costs in untangle_spline (its anchor weight).
constexpr double kSurfaceWeight = 10;
// spline_boundary_error's default sampling.
constexpr int kSamplesPerElement = 4;
// The regional passes: at most kMaxRegions, each over the boundary within kRegionRadius of the
// diagonal of the worst point.
constexpr int kMaxRegions = 16;
constexpr double kRegionRadius = 0.075;
constexpr int kCheckGridRetries = 2;
// A regional pass's node grid: kRegionNodeRefinement times spline_quality's intervals per element
// (3p - 1): see fit_boundary_to_surface.
constexpr int kRegionNodeRefinement = 2;

// A ball of space (V's units): a regional pass frees only the boundary samples in it.
struct Region {
  Eigen::Vector3d center;
  double radius = 0;
};

// One pass of fit_boundary_to_surface: over the whole boundary (region null) or over the samples
// of a region, where it is kept if the max over the region's samples falls and the whole
// boundary's max and rms do not rise. extra: points the check grid holds (untangle_setup).
// between_nodes (if not null): where the states tried had det J <= 0 between the check points (the
// certificate's negative_points before untangle_between_nodes).
SplineSurfaceFitResult surface_pass(Multipatch& fit, const Multipatch& ball, const SurfaceProjector& surface, double diagonal,
                                    double reference_volume, SplineQuality& quality, double above, double scaled_floor,
                                    long work_limit, const Region* region, const std::vector<PatchPoint>& extra,
                                    std::vector<PatchPoint>* between_nodes) {
  const auto start = std::chrono::steady_clock::now();
  const auto seconds = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  const int node_intervals = region ? kRegionNodeRefinement * (3 * fit.patches[0].bases[0].degree() - 1) : 0;
  UntangleSetup setup = untangle_setup(fit, ball, 0, node_intervals, extra);
  const std::vector<PatchPoints>& points = setup.points;
  std::vector<double>& x = setup.x;
  SplineSurfaceFitResult r;
  std::array<std::vector<std::vector<double>>, 2> det;
  long gauss_bad = 0, node_bad = 0;
  double gauss_min = 0, node_min = 0;
  r.work = measure_all(setup, fit, det, gauss_bad, gauss_min, node_bad, node_min);
  const BoundaryError before = spline_boundary_error(fit, surface, diagonal);
  r.max_before = r.max_after = before.max_rel, r.rms_before = r.rms_after = before.rms_rel;
  if (gauss_bad + node_bad > 0) {
    r.seconds = seconds();
    return r;
  }
  // The boundary samples: spline_boundary_error's points (kSamplesPerElement intervals per knot
  // span of both tangential directions of every boundary side), weighted by the trapezoidal rule on
  // the sphere's area element.
  struct Sample {
    int patch, element;
    Eigen::Vector3d uvw;
    double weight;
  };
  std::vector<Sample> samples;
  double area = 0;
  long boundary_elements = 0;
  for (const PatchSide& b : ball.boundary) {
    const PatchPoints& P = points[b.patch];
    const TensorVolume& B = ball.patches[b.patch];
    const int d = side_direction(b.side), e = (d + 1) % 3, f = (d + 2) % 3;
    boundary_elements += static_cast<long>(P.elements[e]) * P.elements[f];
    std::array<std::vector<double>, 3> t, w;
    std::array<std::vector<int>, 3> element;
    for (const int c : {e, f}) {
      t[c] = sample_parameters(B.bases[c], kSamplesPerElement);
      const std::vector<double> knots = B.bases[c].breakpoints();
      for (size_t i = 0; i < t[c].size(); ++i) {
        w[c].push_back(0.5 * (t[c][std::min(i + 1, t[c].size() - 1)] - t[c][i > 0 ? i - 1 : 0]));
        element[c].push_back(std::clamp(static_cast<int>(std::upper_bound(knots.begin(), knots.end(), t[c][i]) - knots.begin()) - 1,
                                        0, P.elements[c] - 1));
      }
    }
    for (size_t j = 0; j < t[f].size(); ++j)
      for (size_t i = 0; i < t[e].size(); ++i) {
        Eigen::Vector3d uvw;
        uvw(d) = side_at_end(b.side) ? B.bases[d].hi() : B.bases[d].lo(), uvw(e) = t[e][i], uvw(f) = t[f][j];
        const Eigen::Matrix3d J = B.jacobian(uvw);
        const double weight = J.col(e).cross(J.col(f)).norm() * w[e][i] * w[f][j];
        int ijk[3];
        ijk[d] = side_at_end(b.side) ? P.elements[d] - 1 : 0, ijk[e] = element[e][i], ijk[f] = element[f][j];
        samples.push_back({b.patch, ijk[0] + P.elements[0] * (ijk[1] + P.elements[1] * ijk[2]), uvw, weight});
        area += weight;
      }
  }
  const auto boundary_points = [&](const Multipatch& net, const std::vector<size_t>& which) {
    std::vector<Eigen::Vector3d> y;
    for (const size_t i : which) y.push_back(net.patches[samples[i].patch].point(samples[i].uvw));
    return y;
  };
  std::vector<size_t> all_samples(samples.size());
  for (size_t i = 0; i < samples.size(); ++i) all_samples[i] = i;
  // The control points near the boundary elements farther than `above` from the surface are free.
  std::vector<std::vector<char>> far(points.size());
  for (size_t p = 0; p < points.size(); ++p) far[p].assign(points[p].in_energy.size(), 0);
  const std::vector<Eigen::Vector3d> y0 = boundary_points(fit, all_samples);
  const std::vector<double> d2 = surface.squared_distances(y0);
  bool any = false;
  for (size_t i = 0; i < samples.size(); ++i)
    if (d2[i] > std::pow(above * before.diagonal, 2) && (!region || (y0[i] - region->center).norm() <= region->radius))
      far[samples[i].patch][samples[i].element] = 1, any = true;
  if (!any) {
    r.seconds = seconds();
    return r;
  }
  choose_unknowns(setup, fit, fit, near_elements(setup, fit, far, 1), true);
  std::fill(setup.anchor.begin(), setup.anchor.end(), std::numeric_limits<double>::quiet_NaN());
  r.free_control_points = setup.unknowns;
  const double weight = kSurfaceWeight * setup.anchor_weight / (area / static_cast<double>(boundary_elements));
  std::vector<std::vector<SurfaceSample>> surf(points.size());
  std::vector<std::pair<int, int>> where;  // (patch, index in surf[patch]) of the samples in the energy
  std::vector<size_t> used;
  for (size_t i = 0; i < samples.size(); ++i) {
    const Sample& S = samples[i];
    SurfaceSample s = surface_sample(fit.patches[S.patch], S.uvw);
    if (std::none_of(s.control.begin(), s.control.end(), [&](int c) { return points[S.patch].free[c] >= 0; })) continue;
    s.weight = weight * S.weight;
    where.emplace_back(S.patch, static_cast<int>(surf[S.patch].size()));
    surf[S.patch].push_back(std::move(s));
    used.push_back(i);
  }
  r.samples = static_cast<long>(used.size());
  SplineEnergy energy(fit, points, setup.unknowns, setup.n, setup.anchor, setup.anchor_weight);
  energy.set_scaled_floor(scaled_floor);
  energy.set_surface(&surf);
  activate_low(setup, ball, det, kActiveBelow);
  activate_boundary_sides(setup, ball);
  std::vector<double> valid = x;
  // The boundary error at the valid states the solves start from, from the samples in the energy
  // and the fixed distances of the others (the samples are spline_boundary_error's): the state with
  // the smallest max whose rms is not above the fit's is the fallback if the latest is not kept.
  double fixed_max2 = 0, fixed_sum2 = 0;
  {
    std::vector<char> in_energy(samples.size(), 0);
    for (const size_t i : used) in_energy[i] = 1;
    for (size_t i = 0; i < samples.size(); ++i)
      if (!in_energy[i]) fixed_max2 = std::max(fixed_max2, d2[i]), fixed_sum2 += d2[i];
  }
  // A regional pass tracks the max over its samples in the energy (the others' do not change).
  double used_max2 = 0;
  for (const size_t i : used) used_max2 = std::max(used_max2, d2[i]);
  const double region_before = std::sqrt(used_max2) / before.diagonal;
  r.region_max_before = r.region_max_after = region_before;
  std::vector<double> best;
  double best_max = region ? region_before : before.max_rel;
  constexpr int kMaxSurfaceSolves = 20, kSurfaceHalvings = 3;
  constexpr double kSurfaceTolerance = 1e-4;
  while (r.solves < kMaxSurfaceSolves && r.work + energy.work() < work_limit) {
    // The targets: the closest surface points of the current boundary.
    std::vector<Eigen::Vector3d> closest, normal;
    const std::vector<Eigen::Vector3d> y = boundary_points(with_unknowns(fit, points, x), used);
    surface.project(y, closest, normal);
    double max2 = fixed_max2, sum2 = fixed_sum2, region2 = 0;
    for (size_t i = 0; i < used.size(); ++i) {
      SurfaceSample& s = surf[where[i].first][where[i].second];
      s.target = closest[i], s.normal = normal[i];
      region2 = std::max(region2, (y[i] - closest[i]).squaredNorm()), sum2 += (y[i] - closest[i]).squaredNorm();
    }
    const double max_rel = std::sqrt(region ? region2 : std::max(max2, region2)) / before.diagonal;
    if (max_rel < best_max && std::sqrt(sum2 / static_cast<double>(samples.size())) / before.diagonal <= before.rms_rel)
      best = x, best_max = max_rel;
    const double e_before = energy.evaluate(x.data(), kBarrierEps, nullptr);
    lbfgs_solve(energy, kBarrierEps, x.data(), work_limit - r.work);
    ++r.solves;
    measure_checks(setup, energy, x.data(), det, gauss_bad, gauss_min, node_bad, node_min);
    if (gauss_bad + node_bad > 0) {
      // Check points outside the energy folded: they join it, and the step from the valid state is
      // halved until no check point folds and the energy is below the solve's start (at most
      // kSurfaceHalvings times; else the solve is undone).
      const long added = activate_low(setup, ball, det, kActiveBelow);
      const std::vector<double> tried = x;
      bool found = false;
      for (int h = 1; h <= kSurfaceHalvings && !found; ++h) {
        const double t = std::ldexp(1.0, -h);
        for (size_t i = 0; i < x.size(); ++i) x[i] = valid[i] + t * (tried[i] - valid[i]);
        measure_checks(setup, energy, x.data(), det, gauss_bad, gauss_min, node_bad, node_min);
        found = gauss_bad + node_bad == 0 && energy.evaluate(x.data(), kBarrierEps, nullptr) < e_before;
      }
      if (found) {
        valid = x;
        continue;
      }
      x = valid;
      measure_checks(setup, energy, x.data(), det, gauss_bad, gauss_min, node_bad, node_min);
      if (added == 0) break;
      continue;
    }
    valid = x;
    const double e_after = energy.evaluate(x.data(), kBarrierEps, nullptr);
    if (activate_low(setup, ball, det, kActiveBelow) == 0 && e_before - e_after <= kSurfaceTolerance * e_after) break;
  }
  for (const PatchPoints& P : points) r.active_points += static_cast<long>(P.active.size());
  r.work += energy.work();
  // The latest valid state, else the fallback: written back if its boundary max falls, its rms does
  // not rise and spline_quality finds det J > 0 everywhere (after untangle_between_nodes where
  // its certificate finds folds between the check points).
  const std::vector<std::pair<const std::vector<double>*, SurfaceState>> states{{&valid, SurfaceState::latest},
                                                                                 {&best, SurfaceState::smallest_max}};
  using Reason = SurfaceRejection::Reason;
  // Why a state's boundary is not kept (its figures into r), if it is not.
  const auto boundary_rejection = [&](const Multipatch& candidate, SurfaceState name) -> std::optional<SurfaceRejection> {
    const BoundaryError after = spline_boundary_error(candidate, surface, before.diagonal);
    r.max_after = after.max_rel, r.rms_after = after.rms_rel;
    if (region) {
      const std::vector<double> a2 = surface.squared_distances(boundary_points(candidate, used));
      r.region_max_after = std::sqrt(*std::max_element(a2.begin(), a2.end())) / before.diagonal;
      if (r.region_max_after >= region_before)
        return SurfaceRejection{name, Reason::region_max_not_falling, region_before, r.region_max_after, 0};
    }
    if (region ? after.max_rel > before.max_rel : after.max_rel >= before.max_rel)
      return SurfaceRejection{name, Reason::max_not_falling, before.max_rel, after.max_rel, 0};
    if (after.rms_rel > before.rms_rel) return SurfaceRejection{name, Reason::rms_rising, before.rms_rel, after.rms_rel, 0};
    return std::nullopt;
  };
  for (const auto& [state, name] : states) {
    if (state->empty()) continue;
    Multipatch candidate = with_unknowns(fit, points, *state);
    // The boundary first (cheap), then the quality checks and the certificate's repair, which moves
    // control points: the boundary again after it.
    std::optional<SurfaceRejection> why = boundary_rejection(candidate, name);
    SplineQuality q;
    if (!why) {
      q = spline_quality(candidate, ball, reference_volume);
      if (q.certificate.negative > quality.certificate.negative) {
        if (between_nodes)
          between_nodes->insert(between_nodes->end(), q.certificate.negative_points.begin(), q.certificate.negative_points.end());
        const CertificateRepairResult c = untangle_between_nodes(candidate, ball, reference_volume, q);
        r.repair_rounds += c.rounds, r.work += c.work;
        why = boundary_rejection(candidate, name);
      }
    }
    if (!why) {
      if (const long folded = q.gauss.nonpositive + q.nodes.nonpositive; folded > 0)
        why = SurfaceRejection{name, Reason::folded_points, 0, 0, folded};
      else if (q.certificate.negative > quality.certificate.negative)
        why = SurfaceRejection{name, Reason::negative_elements, 0, 0, q.certificate.negative};
    }
    if (!why) {
      fit = std::move(candidate);
      quality = std::move(q);
      r.improved = true;
      r.kept_state = name;
      r.rejected.clear();
      break;
    }
    r.rejected.push_back(*why);
  }
  r.seconds = seconds();
  return r;
}

}  // namespace

const char* to_string(SurfaceState state) {
  switch (state) {
    case SurfaceState::latest: return "latest";
    case SurfaceState::smallest_max: return "smallest max";
    case SurfaceState::none: break;
  }
  return "none";
}

std::string to_string(const SurfaceRejection& r) {
  const auto change = [&] { return " (" + std::to_string(r.before) + " -> " + std::to_string(r.after) + ")"; };
  std::string why;
  switch (r.reason) {
    case SurfaceRejection::Reason::region_max_not_falling: why = "the max in the region would not fall" + change(); break;
    case SurfaceRejection::Reason::max_not_falling: why = "the boundary max would not fall" + change(); break;
    case SurfaceRejection::Reason::rms_rising: why = "the boundary rms would rise" + change(); break;
    case SurfaceRejection::Reason::folded_points: why = "det J <= 0 at " + std::to_string(r.count) + " points"; break;
    case SurfaceRejection::Reason::negative_elements:
      why = "the certificate finds " + std::to_string(r.count) + " negative elements";
      break;
  }
  return std::string(to_string(r.state)) + ": " + why;
}

std::string to_string(const std::vector<SurfaceRejection>& rejections) {
  std::string s;
  for (const SurfaceRejection& r : rejections) s += (s.empty() ? "" : "; ") + to_string(r);
  return s;
}

SplineSurfaceFitResult fit_boundary_to_surface(Multipatch& fit, const Multipatch& ball, const RowMatrixX3d& V,
                                               const RowMatrixX3i& F, double reference_volume, SplineQuality& quality,
                                               double above, double regions_above, long work_limit, double scaled_floor) {
  const auto start = std::chrono::steady_clock::now();
  const SurfaceProjector surface(V, F);
  const double diagonal = (V.colwise().maxCoeff() - V.colwise().minCoeff()).norm();
  SplineSurfaceFitResult r =
      surface_pass(fit, ball, surface, diagonal, reference_volume, quality, above, scaled_floor, work_limit, nullptr, {}, nullptr);
  // Regional passes: one L-BFGS over the whole boundary takes steps no longer than its stiffest
  // spot allows, so where spots far apart need to move, each moves slowly; a pass over one
  // spot's region moves it farther.
  for (int k = 0; k < kMaxRegions && regions_above > 0 && r.free_control_points > 0; ++k) {
    const BoundaryError e = spline_boundary_error(fit, surface, diagonal);
    if (e.max_rel <= regions_above) break;
    const Region region{e.max_point, kRegionRadius * diagonal};
    // Where the certificate found folds between the check points, the pass runs again with them in
    // the check grid, so the barrier holds there (at most kCheckGridRetries times).
    std::vector<PatchPoint> extra;
    SplineSurfaceFitResult s;
    for (int retry = 0; retry <= kCheckGridRetries; ++retry) {
      std::vector<PatchPoint> folds;
      s = surface_pass(fit, ball, surface, diagonal, reference_volume, quality, above, scaled_floor, work_limit, &region, extra, &folds);
      r.solves += s.solves, r.repair_rounds += s.repair_rounds, r.work += s.work;
      r.passes.push_back({region.center, s.region_max_before, s.region_max_after, s.max_after, s.rms_after,
                          s.free_control_points, s.solves, s.seconds, s.kept_state, s.rejected, static_cast<int>(extra.size())});
      if (s.improved || folds.empty()) break;
      extra.insert(extra.end(), folds.begin(), folds.end());
    }
    if (!s.improved) break;
    ++r.regions;
    r.improved = true, r.max_after = s.max_after, r.rms_after = s.rms_after;
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

}  // namespace ballmap
