// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/fit/spline_untangle.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>

#include "ballmap/core/foldover_free.h"
#include "ballmap/fit/spline_quality.h"
#include "spline_energy.h"

namespace ballmap {

using namespace detail;

namespace {

// The boundary global dofs of `dofs` whose control points differ between a and b, and the largest
// such move.
std::pair<int, double> boundary_moves(const MultipatchDofs& dofs, const Multipatch& a, const Multipatch& b) {
  std::vector<char> seen(dofs.count, 0);
  std::pair<int, double> r{0, 0.0};
  for (size_t p = 0; p < a.patches.size(); ++p)
    for (int i = 0; i < a.patches[p].control.rows(); ++i)
      if (const int g = dofs.global[p][i]; dofs.on_boundary[g] && !seen[g]) {
        seen[g] = 1;
        const double move = (b.patches[p].control.row(i) - a.patches[p].control.row(i)).norm();
        r.first += move > 0;
        r.second = std::max(r.second, move);
      }
  return r;
}

}  // namespace

double spline_untangle_energy(const Multipatch& fit, const Multipatch& ball, double eps, int node_intervals,
                              Eigen::VectorXd* gradient) {
  UntangleSetup s = untangle_setup(fit, ball, 0, std::max(node_intervals, 1));
  choose_unknowns(s, fit, fit, std::vector<char>(s.dofs.count, 1), false);
  if (node_intervals > 0)
    for (int p = 0; p < static_cast<int>(s.points.size()); ++p)
      for (int q = 0; q < static_cast<int>(s.points[p].checks[1].ball_det.size()); ++q)
        if (s.points[p].checks[1].ball_det[q] > 0) activate(s, ball, p, 1, q);
  const SplineEnergy energy(fit, s.points, s.unknowns, s.n, s.anchor, s.anchor_weight);
  if (gradient) gradient->resize(energy.num_parameters());
  return energy.evaluate(s.x.data(), eps, gradient ? gradient->data() : nullptr);
}

SplineUntangleResult untangle_spline(Multipatch& fit, const Multipatch& ball, int gauss_points_per_direction,
                                     int node_intervals, long work_limit, const std::vector<PatchPoint>& extra_points) {
  const auto start = std::chrono::steady_clock::now();
  const auto seconds = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  UntangleSetup setup = untangle_setup(fit, ball, gauss_points_per_direction, node_intervals, extra_points);
  const std::vector<PatchPoints>& points = setup.points;
  std::vector<double>& x = setup.x;
  SplineUntangleResult r;
  for (const PatchPoints& P : points) {
    r.points += static_cast<long>(P.checks[0].ball_det.size());
    r.node_points += static_cast<long>(P.checks[1].ball_det.size());
  }
  Multipatch work = fit;  // the fixed control points of a round and, after it, the state the next starts from
  // det J_fit on both check grids at x (energy: the round's, it reads the fixed points from work).
  std::array<std::vector<std::vector<double>>, 2> det;
  const auto measure = [&](const SplineEnergy& energy, long& gauss_bad, double& gauss_min, long& node_bad,
                           double& node_min) {
    measure_checks(setup, energy, x.data(), det, gauss_bad, gauss_min, node_bad, node_min);
  };
  r.work = measure_all(setup, work, det, r.nonpositive_before, r.min_det_before, r.node_nonpositive_before,
                       r.min_node_det_before);
  const int interior = setup.unknowns;
  r.nonpositive_after = r.nonpositive_before, r.min_det_after = r.min_det_before;
  r.node_nonpositive_after = r.node_nonpositive_before, r.min_node_det_after = r.min_node_det_before;
  const long bad_before = r.nonpositive_before + r.node_nonpositive_before;
  if (bad_before == 0 || interior == 0) {
    r.success = bad_before == 0;
    r.seconds = seconds();
    return r;
  }

  // Rounds on growing neighbourhoods of the folds: the control points whose functions are nonzero
  // within `rings` elements of a folded check point are free, the rest of the net stays; the
  // boundary ones too (anchored) after the first round, for the folds that come with the fitted
  // boundary surface. A round whose unknowns are the last round's is skipped. Each round runs an ε
  // continuation (as flipfix's run_schedule with Garanzha et al.'s rule) over the Gauss points of
  // the elements it can change and an active set of check points there: after every solve both
  // check grids are evaluated and their new low points join the energy. A round ends at success,
  // at convergence, or after kStallSolves solves without progress.
  struct Round {
    int rings;
    bool boundary;
  };
  constexpr Round kRounds[] = {{1, false}, {1, true}, {2, true}, {4, true}};
  constexpr int kStallSolves = 10;
  std::vector<char> last_unknowns;  // global dofs: unknown in the last round
  long best_bad = bad_before;
  Multipatch best_net = fit;  // the state with the fewest folded check points (the latest of equals)
  // Garanzha et al.'s first ε: a fifth of the deepest fold's D, so a nearly valid fit starts close
  // to the barrier instead of being smoothed away.
  const auto first_eps = [](double d_min) { return std::sqrt(1e-12 + 0.04 * std::pow(std::min(d_min, 0.0), 2)); };
  double eps = 0;  // ε of the continuation; 0 before the first round
  for (const Round& round : kRounds) {
    if (best_bad == 0 || r.work >= work_limit) break;
    // Half the work left, the last round all of it.
    const long round_work = &round == &kRounds[std::size(kRounds) - 1] ? work_limit - r.work : (work_limit - r.work) / 2;
    std::vector<char> movable = near_low(setup, work, det, round.rings, 0);
    for (int g = 0; g < setup.dofs.count; ++g) movable[g] = movable[g] && (round.boundary || !setup.dofs.on_boundary[g]);
    if (movable == last_unknowns) continue;
    last_unknowns = movable;
    ++r.rounds;
    choose_unknowns(setup, fit, work, movable, round.boundary);
    const SplineEnergy energy(work, points, setup.unknowns, setup.n, setup.anchor, setup.anchor_weight);
    r.free_control_points = setup.unknowns;
    activate_low(setup, ball, det, kActiveBelow);
    if (round.boundary) activate_boundary_sides(setup, ball);
    // The round's state with the fewest folded check points (at first the state it starts from) and
    // the smallest D over the check points there and at the latest state.
    std::vector<double> round_best = x;
    long round_best_bad = std::numeric_limits<long>::max();
    double round_best_min = -std::numeric_limits<double>::infinity(), last_min = round_best_min;
    long energy_bad = 0;
    double energy_min = 0;
    std::tie(energy_bad, energy_min) = energy.det_stats(x.data());
    // The continuation goes on where the last round left it, unless the new elements bring a fold
    // that needs less.
    eps = eps > 0 ? std::min(eps, first_eps(energy_min)) : first_eps(energy_min);
    int valid_solves = 0;   // solves since the first state with det J > 0 at every check point
    int stalled_solves = 0;  // solves without progress
    long fewest_energy_bad = energy_bad;
    for (int solve = 0; solve < kMaxOuterIterations && energy.work() < round_work; ++solve) {
      const double e_before = energy.evaluate(x.data(), eps, nullptr);
      ++r.outer_iterations;
      r.lbfgs_iterations += lbfgs_solve(energy, eps, x.data(), round_work);
      const double e_after = energy.evaluate(x.data(), eps, nullptr);
      std::tie(energy_bad, energy_min) = energy.det_stats(x.data());
      const bool barrier = eps <= kBarrierEps;
      long gauss_bad = 0, node_bad = 0;
      double gauss_min = 0, node_min = 0;
      measure(energy, gauss_bad, gauss_min, node_bad, node_min);
      // Progress: fewer folded check points than the best state, or fewer folded points of the energy
      // than before in this round (deep folds unfold through states with more shallow ones).
      ++stalled_solves;
      if (energy_bad < fewest_energy_bad) fewest_energy_bad = energy_bad, stalled_solves = 0;
      last_min = std::min(gauss_min, node_min);
      if (gauss_bad + node_bad <= round_best_bad)
        round_best = x, round_best_bad = gauss_bad + node_bad, round_best_min = last_min;
      if (gauss_bad + node_bad <= best_bad) {
        if (gauss_bad + node_bad < best_bad) stalled_solves = 0;
        best_bad = gauss_bad + node_bad;
        best_net = with_unknowns(work, points, x);
        r.nonpositive_after = gauss_bad, r.min_det_after = gauss_min;
        r.node_nonpositive_after = node_bad, r.min_node_det_after = node_min;
      }
      // det J > 0 at every check point: a few more solves raise the smallest D (a solve that folds
      // some check point again is not kept, best is the latest valid state).
      if (best_bad == 0 && ++valid_solves > kPolishSolves) break;
      if (best_bad > 0 && stalled_solves >= kStallSolves) break;
      // The active set grows from states with every D of the energy > 0 only (during the continuation
      // the check grids fold and unfold with it); new folded points need a fresh ε.
      if (energy_bad == 0 && activate_low(setup, ball, det, kActiveBelow) > 0) {
        ++r.active_set_updates;
        std::tie(energy_bad, energy_min) = energy.det_stats(x.data());
        eps = energy_bad == 0 ? kBarrierEps : first_eps(energy_min);
        continue;
      }
      // No new low check point: converged at the barrier, or only check points with det J_ball <= 0 are folded.
      if (energy_bad == 0 && barrier && e_before - e_after <= kEnergyTolerance * e_after) break;
      eps = energy_bad == 0 ? kBarrierEps : garanzha_eps(eps, e_before, e_after, energy_min);
    }
    r.active_points = 0;
    for (const PatchPoints& P : points) r.active_points += static_cast<long>(P.active.size());
    // The next round starts from the latest state, which the continuation has brought closest to the
    // barrier (deep folds unfold through states with more shallow ones), unless the round's best
    // state has the larger smallest D; det there gives the next round's neighbourhood.
    if (last_min < round_best_min) {
      x = std::move(round_best);
      long gauss_bad = 0, node_bad = 0;
      double gauss_min = 0, node_min = 0;
      measure(energy, gauss_bad, gauss_min, node_bad, node_min);
    }
    work = with_unknowns(work, points, x);
    r.work += energy.work();
  }
  r.success = best_bad == 0;
  if (best_bad < bad_before) {
    work = std::move(best_net);
    std::tie(r.boundary_moved, r.boundary_max_move) = boundary_moves(setup.dofs, fit, work);
    fit = std::move(work);
  }
  r.seconds = seconds();
  return r;
}

FoldedElements folded_elements(const Multipatch& fit, const Multipatch& ball) {
  UntangleSetup s = untangle_setup(fit, ball, 0, 0);
  std::array<std::vector<std::vector<double>>, 2> det;
  long gauss_bad = 0, node_bad = 0;
  double gauss_min = 0, node_min = 0;
  measure_all(s, fit, det, gauss_bad, gauss_min, node_bad, node_min);
  return {low_elements(s, det, 0), gauss_bad + node_bad};
}

CertificateRepairResult untangle_between_nodes(Multipatch& fit, const Multipatch& ball, double reference_volume,
                                               SplineQuality& quality, int rounds, long work_limit) {
  CertificateRepairResult r;
  r.negative_before = r.negative_after = quality.certificate.negative;
  std::vector<PatchPoint> extra;
  for (; r.rounds < rounds && quality.gauss.nonpositive + quality.nodes.nonpositive == 0 && quality.certificate.negative > 0;
       ++r.rounds) {
    extra.insert(extra.end(), quality.certificate.negative_points.begin(), quality.certificate.negative_points.end());
    const SplineUntangleResult u = untangle_spline(fit, ball, 0, 0, work_limit, extra);
    quality = spline_quality(fit, ball, reference_volume);
    r.work += u.work, r.seconds += u.seconds;
    r.negative_after = quality.certificate.negative;
  }
  return r;
}

namespace {

// The check points of both grids of `points` where the scaled Jacobian of `state` is <= scaled_below
// and det J_ball > 0, as (patch, grid, point).
std::vector<std::array<int, 3>> skewed_points(const std::vector<PatchPoints>& points, const Multipatch& state,
                                              double scaled_below) {
  std::vector<std::array<int, 3>> skewed;
  for (int p = 0; p < static_cast<int>(points.size()); ++p)
    for (int grid = 0; grid < 2; ++grid) {
      const CheckGrid& G = points[p].checks[grid];
      const int mu = static_cast<int>(G.dirs[0].node.size()), mv = static_cast<int>(G.dirs[1].node.size());
      state.patches[p].for_each_grid_jacobian({G.dirs[0].node, G.dirs[1].node, G.dirs[2].node},
                                              [&](int i, int j, int k, const Eigen::Matrix3d& J) {
                                                const int q = i + mu * (j + mv * k);
                                                if (G.ball_det[q] > 0 && scaled_jacobian(J) <= scaled_below)
                                                  skewed.push_back({p, grid, q});
                                              });
    }
  return skewed;
}

// Puts the skewed points that are not yet in the energy and lie on its elements into it; returns
// how many joined.
long activate_skewed(UntangleSetup& setup, const Multipatch& ball, const std::vector<std::array<int, 3>>& skewed) {
  long joined = 0;
  for (const auto& [p, grid, q] : skewed)
    if (const PatchPoints& P = setup.points[p];
        !P.checks[grid].is_active[q] && P.checks[grid].may_activate && P.in_energy[element_of(P, P.checks[grid], q)])
      activate(setup, ball, p, grid, q), ++joined;
  return joined;
}

// One stage of improve_spline: the interior control points near the low points, or (boundary) the
// boundary ones too, tied (scaled_below 0: the volume ratio's trigger only).
SplineImproveResult improve_stage(Multipatch& fit, const Multipatch& ball, double reference_volume, SplineQuality& quality,
                                  double below, double scaled_below, long work_limit, bool boundary) {
  const auto start = std::chrono::steady_clock::now();
  const auto seconds = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  UntangleSetup setup = untangle_setup(fit, ball, 0, 0);
  const std::vector<PatchPoints>& points = setup.points;
  std::vector<double>& x = setup.x;
  SplineImproveResult r;
  std::array<std::vector<std::vector<double>>, 2> det;
  long gauss_bad = 0, node_bad = 0;
  double gauss_min = 0, node_min = 0;
  r.work = measure_all(setup, fit, det, gauss_bad, gauss_min, node_bad, node_min);
  r.min_det_before = r.min_det_after = std::min(gauss_min, node_min);
  r.min_scaled_before = r.min_scaled_after = std::min(quality.gauss.min_scaled, quality.nodes.min_scaled);
  if (gauss_bad + node_bad > 0 || !(r.min_det_before <= below || r.min_scaled_before <= scaled_below)) {
    r.seconds = seconds();
    return r;
  }
  // The check points with a scaled Jacobian <= scaled_below and their elements.
  const std::vector<std::array<int, 3>> skewed =
      scaled_below > 0 ? skewed_points(points, fit, scaled_below) : std::vector<std::array<int, 3>>{};
  std::vector<std::vector<char>> skewed_elements(points.size());
  for (size_t p = 0; p < points.size(); ++p) skewed_elements[p].assign(points[p].in_energy.size(), 0);
  for (const auto& [p, grid, q] : skewed) skewed_elements[p][element_of(points[p], points[p].checks[grid], q)] = 1;
  // The control points near the low points (the boundary ones anchored), those of their elements
  // and the nodes on the sphere there in the energy, the barrier (ε = 0) minimized from the valid fit.
  std::vector<char> movable = near_low(setup, fit, det, 1, below);
  const std::vector<char> near_skewed = near_elements(setup, fit, skewed_elements, 1);
  for (size_t g = 0; g < movable.size(); ++g) movable[g] = movable[g] || near_skewed[g];
  choose_unknowns(setup, fit, fit, movable, boundary);
  r.free_control_points = setup.unknowns;
  if (setup.unknowns == 0) {
    r.seconds = seconds();
    return r;
  }
  SplineEnergy energy(fit, points, setup.unknowns, setup.n, setup.anchor, setup.anchor_weight);
  energy.set_scaled_floor(scaled_below);
  activate_low(setup, ball, det, below);
  if (boundary) activate_boundary_sides(setup, ball);
  activate_skewed(setup, ball, skewed);
  const std::vector<double> setup_start = x;
  std::vector<double> valid = x;  // the latest state with det J > 0 at every check point
  double valid_min = r.min_det_before;
  while (r.work + energy.work() < work_limit) {
    const double e_before = energy.evaluate(x.data(), kBarrierEps, nullptr);
    lbfgs_solve(energy, kBarrierEps, x.data(), work_limit - r.work);
    ++r.solves;
    measure_checks(setup, energy, x.data(), det, gauss_bad, gauss_min, node_bad, node_min);
    if (gauss_bad + node_bad > 0) {
      // A check point outside the energy folded between its points: it joins, and the solve is undone.
      const long added = activate_low(setup, ball, det, 0);
      x = valid;
      measure_checks(setup, energy, x.data(), det, gauss_bad, gauss_min, node_bad, node_min);
      if (added == 0) break;
      continue;
    }
    valid = x, valid_min = std::min(gauss_min, node_min);
    const double e_after = energy.evaluate(x.data(), kBarrierEps, nullptr);
    // Points that became skewed join the energy, so that its floor holds there too.
    long joined = activate_low(setup, ball, det, below);
    if (scaled_below > 0) joined += activate_skewed(setup, ball, skewed_points(points, with_unknowns(fit, points, x), scaled_below));
    if (joined == 0 && e_before - e_after <= kEnergyTolerance * e_after) break;
  }
  for (const PatchPoints& P : points) r.active_points += static_cast<long>(P.active.size());
  r.work += energy.work();
  if (r.solves > 0 && valid != setup_start) {
    Multipatch improved = with_unknowns(fit, points, valid);
    SplineQuality q = spline_quality(improved, ball, reference_volume);
    r.min_scaled_after = std::min(q.gauss.min_scaled, q.nodes.min_scaled);
    // Kept only if the certificate finds no element negative that was not before.
    if ((valid_min > r.min_det_before || r.min_scaled_after > r.min_scaled_before) &&
        valid_min >= std::min(r.min_det_before, below) && r.min_scaled_after >= r.min_scaled_before &&
        q.gauss.nonpositive + q.nodes.nonpositive == 0 && q.certificate.negative <= quality.certificate.negative) {
      std::tie(r.boundary_moved, r.boundary_max_move) = boundary_moves(setup.dofs, fit, improved);
      fit = std::move(improved);
      quality = std::move(q);
      r.min_det_after = valid_min;
      r.improved = true;
    }
  }
  r.seconds = seconds();
  return r;
}

}  // namespace

SplineImproveResult improve_spline(Multipatch& fit, const Multipatch& ball, double reference_volume, SplineQuality& quality,
                                   double below, double scaled_below, long work_limit) {
  SplineImproveResult r = improve_stage(fit, ball, reference_volume, quality, below, 0, work_limit, false);
  const double min_det = r.improved ? r.min_det_after : r.min_det_before;
  const double min_scaled = std::min(quality.gauss.min_scaled, quality.nodes.min_scaled);
  if (!(min_det <= below || min_scaled <= scaled_below) || r.work >= work_limit) return r;
  const SplineImproveResult b = improve_stage(fit, ball, reference_volume, quality, below, scaled_below, work_limit - r.work, true);
  r.free_control_points = std::max(r.free_control_points, b.free_control_points);
  r.active_points = std::max(r.active_points, b.active_points);
  r.solves += b.solves, r.work += b.work, r.seconds += b.seconds;
  r.boundary_moved = b.boundary_moved, r.boundary_max_move = b.boundary_max_move;
  if (b.improved || !r.improved) r.min_det_after = b.min_det_after, r.min_scaled_after = b.min_scaled_after;
  r.improved = r.improved || b.improved;
  return r;
}

}  // namespace ballmap
