// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/fit/fit_spline.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "ballmap/core/boundary.h"
#include "ballmap/core/geometry.h"
#include "ballmap/fit/boundary_refinement.h"
#include "ballmap/fit/iga_poisson.h"
#include "ballmap/fit/multipatch_dofs.h"

namespace ballmap {

namespace {

// Seconds since `start`.
double since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// A log line from stream pieces.
template <class... Parts>
void say(const std::function<void(const std::string&)>& log, const Parts&... parts) {
  if (!log) return;
  std::ostringstream s;
  (s << ... << parts);
  log(s.str());
}

// The refinement's last least-squares fit, kept while it is on the final layout at the base
// penalty: the first attempt would fit exactly that again.
struct LastFit {
  Multipatch spline;
  FitStats stats;
};

// Error-driven knot lines (SplineFitOptions::Refinement) on `layout`, `knots` in and out.
std::optional<LastFit> refine_knot_lines(const TetMesh& ball, const RowMatrixX3d& source, const RowMatrixX3i& surface,
                                         double diagonal, const SplineFitOptions& options, Multipatch& layout,
                                         CubedSphereKnots& knots, std::vector<double>& refined_max,
                                         const std::function<void(const std::string&)>& log) {
  const SplineFitOptions::Refinement& r = options.refinement;
  std::optional<LastFit> last;
  const int budget = r.budget_factor * number_dofs(layout).count;
  // The round before: its layout, knots and fit, kept while the next round is judged.
  std::optional<std::pair<Multipatch, CubedSphereKnots>> coarser;
  std::optional<LastFit> coarser_fit;
  for (int round = 0; round <= r.rounds; ++round) {
    FitStats s;
    Multipatch m = fit_inverse_map(ball, source, layout, options.fit, &s);
    const std::vector<BoundaryElementError> errors = boundary_element_errors(m, source, surface);
    last = LastFit{std::move(m), s};
    double worst = 0;
    for (const BoundaryElementError& e : errors) worst = std::max(worst, e.max);
    if (coarser && r.min_gain > 0 && worst > (1 - r.min_gain) * refined_max.back() * diagonal) {
      say(log, "refinement ", round, " dropped: boundary max error ", refined_max.back(), " -> ", worst / diagonal,
          " of the diagonal");
      layout = std::move(coarser->first), knots = coarser->second, last = std::move(coarser_fit);
      refined_max.pop_back();
      break;
    }
    if (worst <= r.above * diagonal || round == r.rounds) break;
    // Only the worst elements: the knot lines run through the whole ball, so each costs ~(n+p)²
    // control points per patch it crosses.
    const CubedSphereKnots next = refine_far_boundary_elements(knots, errors, std::max(r.above * diagonal, r.mark_fraction * worst));
    Multipatch finer = cubed_sphere_ball(options.fit.degree, next);
    if (number_dofs(finer).count > budget) break;
    if (r.iga_levels > 0 && iga_finest_functions(finer, r.iga_levels) > r.max_iga_functions) break;
    refined_max.push_back(worst / diagonal);
    say(log, "refinement ", round + 1, ": boundary max error ", worst / diagonal, " of the diagonal; knot spans per axis ",
        next.axes[0].size() - 1, " ", next.axes[1].size() - 1, " ", next.axes[2].size() - 1, ", ", number_dofs(finer).count,
        " control points");
    coarser.emplace(std::move(layout), knots), coarser_fit = std::move(last);
    knots = next, layout = std::move(finer);
    last.reset();
  }
  return last;
}

// Local smoothing (SplineFitOptions::LocalSmoothing) of the least-squares fit m on `layout` with
// the fit options `fit`, quality its spline_quality: m, s and quality in and out; returns the
// rounds that were kept.
int smooth_folds(const TetMesh& ball, const RowMatrixX3d& source, const Multipatch& layout, const FitOptions& fit,
                 const SplineFitOptions::LocalSmoothing& o, double volume, Multipatch& m, FitStats& s,
                 SplineQuality& quality, const std::function<void(const std::string&)>& log) {
  const long folded = quality.gauss.nonpositive + quality.nodes.nonpositive;
  if (o.rounds <= 0 || folded <= o.above * (quality.gauss.points + quality.nodes.points)) return 0;
  FoldedElements folds = folded_elements(m, layout);
  ElementFactors factors(layout.patches.size());
  for (size_t p = 0; p < layout.patches.size(); ++p) factors[p].assign(folds.marked[p].size(), 1.0);
  int kept = 0;
  for (int round = 0; round < o.rounds && folds.folded > 0; ++round) {
    ElementFactors next = factors;
    for (size_t p = 0; p < layout.patches.size(); ++p) {
      std::array<int, 3> n{};
      for (int d = 0; d < 3; ++d) n[d] = static_cast<int>(layout.patches[p].bases[d].breakpoints().size()) - 1;
      std::vector<double>& f = next[p];
      for (size_t e = 0; e < f.size(); ++e)
        if (folds.marked[p][e]) f[e] *= o.factor;
      // Graded: sweeps until no element is below its largest neighbour's factor over `grade`.
      for (bool changed = true; changed;) {
        changed = false;
        for (int k = 0; k < n[2]; ++k)
          for (int j = 0; j < n[1]; ++j)
            for (int i = 0; i < n[0]; ++i) {
              double& fe = f[i + n[0] * (j + n[1] * k)];
              for (int c = std::max(k - 1, 0); c <= std::min(k + 1, n[2] - 1); ++c)
                for (int b = std::max(j - 1, 0); b <= std::min(j + 1, n[1] - 1); ++b)
                  for (int a = std::max(i - 1, 0); a <= std::min(i + 1, n[0] - 1); ++a)
                    if (const double g = f[a + n[0] * (b + n[1] * c)] / o.grade; g > fe) fe = g, changed = true;
            }
      }
    }
    FitStats next_stats;
    Multipatch smoother = fit_inverse_map(ball, source, layout, fit, &next_stats, next);
    FoldedElements next_folds = folded_elements(smoother, layout);
    say(log, "local smoothing ", round + 1, ": det J <= 0 at ", folds.folded, " -> ", next_folds.folded, " points");
    if (next_folds.folded >= folds.folded) break;
    m = std::move(smoother), s = next_stats, folds = std::move(next_folds), factors = std::move(next);
    ++kept;
  }
  if (kept > 0) quality = spline_quality(m, layout, volume);
  return kept;
}

// One attempt's outcome: the fit after untangling and certificate repair, and its folds.
struct Attempt {
  Multipatch spline;
  FitStats stats;
  SplineQuality quality;
  std::optional<SplineUntangleResult> untangle;
  long untangle_before = 0, untangle_after = 0;
  std::optional<CertificateRepairResult> certificate_repair;
};

// The attempt on the least-squares fit m with its spline_quality: untangling and certificate repair.
Attempt run_attempt(Multipatch m, const FitStats& s, SplineQuality quality, const Multipatch& layout, double volume,
                    double smoothing, double diagonal, const std::function<void(const std::string&)>& log) {
  Attempt a{std::move(m), s, std::move(quality), {}, 0, 0, {}};
  const long fitted = a.quality.gauss.nonpositive + a.quality.nodes.nonpositive;
  if (fitted > 0) {
    say(log, "det J <= 0 at ", fitted, " points with smoothing ", smoothing);
    const SplineUntangleResult u = untangle_spline(a.spline, layout);
    a.quality = spline_quality(a.spline, layout, volume);
    a.untangle = u;
    a.untangle_before = fitted;
    a.untangle_after = a.quality.gauss.nonpositive + a.quality.nodes.nonpositive;
    say(log, "untangling: det J <= 0 at ", fitted, " -> ", a.untangle_after, " points, ", u.active_set_updates,
        " active-set updates, ", u.rounds, " rounds (last: ", u.free_control_points, " free control points, ", u.active_points,
        " check points in the energy), ", u.boundary_moved, " boundary control points moved (at most ",
        u.boundary_max_move / diagonal, " of the diagonal), ", u.work, " point evaluations, ", u.seconds, " s");
  }
  // Folds between the nodes (det J > 0 at every check point, elements the certificate proves
  // negative): their points with det J <= 0 join the untangling's node grid.
  if (const CertificateRepairResult c = untangle_between_nodes(a.spline, layout, volume, a.quality); c.rounds > 0) {
    say(log, "det J <= 0 between the nodes on ", c.negative_before, " elements (certificate) with smoothing ", smoothing, ": ",
        c.rounds, " untangling rounds with their points in the node grid: ", c.negative_after, " negative elements, ",
        a.quality.gauss.nonpositive + a.quality.nodes.nonpositive, " folded check points after, ", c.work,
        " point evaluations, ", c.seconds, " s");
    a.certificate_repair = c;
  }
  return a;
}

Multipatch layout_of(const SplineFitOptions& options, const CubedSphereKnots& knots) {
  return options.fit.layout == BallLayout::seven ? cubed_sphere_ball(options.fit.degree, knots)
                                                 : ball_layout(options.fit.layout, options.fit.degree, options.fit.elements);
}

}  // namespace

SplineFitResult fit_spline(const TetMesh& ball, const RowMatrixX3d& source, const SplineFitOptions& options,
                           const std::function<void(const std::string&)>& log) {
  const auto start = std::chrono::steady_clock::now();
  if (options.attempts < 1) throw std::invalid_argument("fit_spline: attempts must be >= 1");
  if (!(options.local_smoothing.factor >= 1) || !(options.local_smoothing.grade >= 1))
    throw std::invalid_argument("fit_spline: local smoothing factor and grade must be >= 1");
  SplineFitResult result;
  const double volume = total_volume(TetMesh{source, ball.T});
  const RowMatrixX3i surface = boundary_faces(ball.T);
  const double diagonal = (source.colwise().maxCoeff() - source.colwise().minCoeff()).norm();

  CubedSphereKnots knots = CubedSphereKnots::uniform(options.fit.elements);
  Multipatch layout = ball_layout(options.fit.layout, options.fit.degree, options.fit.elements);
  std::optional<LastFit> last_fit;
  if (options.knot_lines) {
    if (options.fit.layout != BallLayout::seven) throw std::invalid_argument("fit_spline: knot lines need the seven-patch layout");
    knots = *options.knot_lines;
    layout = cubed_sphere_ball(options.fit.degree, knots);
  } else if (options.fit.layout == BallLayout::seven && options.refinement.above > 0) {
    const auto t = std::chrono::steady_clock::now();
    last_fit = refine_knot_lines(ball, source, surface, diagonal, options, layout, knots, result.refinement_max_errors, log);
    result.phase_seconds.refinement = since(t);
  }

  // The attempts, on the refined layout first; if folds survive every attempt there (refined
  // elements fold more and untangle slower), once more on the uniform layout, keeping whichever
  // leaves fewer folds.
  std::optional<Attempt> kept;
  long folds = 0;
  CubedSphereKnots kept_knots = knots;
  for (int pass = 0; pass < 2; ++pass) {
    if (pass == 1) {
      if (folds == 0 || result.refinement_max_errors.empty()) break;
      say(log, "folds remain on the refined layout: fitting the uniform layout instead");
      knots = CubedSphereKnots::uniform(options.fit.elements);
      layout = ball_layout(options.fit.layout, options.fit.degree, options.fit.elements);
    }
    for (int attempt = 0; attempt < options.attempts; ++attempt) {
      FitOptions fit = options.fit;
      fit.smoothing = options.fit.smoothing * std::pow(10.0, 0.5 * attempt);
      FitStats s;
      Multipatch m;
      if (pass == 0 && attempt == 0 && last_fit) {
        m = std::move(last_fit->spline), s = last_fit->stats;
        last_fit.reset();
      } else {
        const auto t = std::chrono::steady_clock::now();
        m = fit_inverse_map(ball, source, layout, fit, &s);
        result.phase_seconds.least_squares += since(t);
      }
      result.smoothing_tried.push_back(fit.smoothing);
      auto t = std::chrono::steady_clock::now();
      SplineQuality quality = spline_quality(m, layout, volume);
      result.phase_seconds.untangling += since(t);
      t = std::chrono::steady_clock::now();
      const int smoothed = smooth_folds(ball, source, layout, fit, options.local_smoothing, volume, m, s, quality, log);
      result.phase_seconds.least_squares += since(t);
      t = std::chrono::steady_clock::now();
      Attempt a = run_attempt(std::move(m), s, std::move(quality), layout, volume, fit.smoothing, diagonal, log);
      result.phase_seconds.untangling += since(t);
      const long after = a.quality.folds();
      if (!kept || after < folds) {
        kept = std::move(a), folds = after, result.smoothing = fit.smoothing, result.local_smoothing_rounds = smoothed;
        kept_knots = knots, result.refinement_dropped = pass == 1;
      }
      if (after == 0 || fit.smoothing == 0) break;
    }
  }
  result.knots = kept_knots;
  result.layout = layout_of(options, result.knots);
  result.spline = std::move(kept->spline);
  result.stats = kept->stats;
  result.quality = kept->quality;
  result.untangle = kept->untangle;
  result.untangle_points_before = kept->untangle_before;
  result.untangle_points_after = kept->untangle_after;
  result.certificate_repair = kept->certificate_repair;

  // Quality: where the valid fit comes close to collapse, the interior control points nearby
  // minimize the barrier.
  if (folds == 0 && (options.improve_below > 0 || options.improve_scaled_below > 0)) {
    const auto t = std::chrono::steady_clock::now();
    const SplineImproveResult i = improve_spline(result.spline, result.layout, volume, result.quality, options.improve_below,
                                                   options.improve_scaled_below);
    if (i.free_control_points > 0) {
      say(log, "quality: ",
          i.improved ? "kept" : "not kept (neither the smallest volume ratio nor the min scaled Jacobian would rise without the other falling)",
          ": smallest volume ratio ",
          i.min_det_before, " -> ", i.min_det_after, ", min scaled Jacobian ", i.min_scaled_before, " -> ", i.min_scaled_after,
          ", ", i.free_control_points, " free control points, ", i.boundary_moved, " boundary control points moved (at most ",
          i.boundary_max_move / diagonal, " of the diagonal), ", i.solves, " solves, ", i.work, " point evaluations, ",
          i.seconds, " s");
      result.improve = i;
    }
    result.phase_seconds.quality = since(t);
  }
  // Boundary fidelity: the surface pass and its regional passes.
  if (folds == 0 && options.surface_above > 0) {
    const auto t = std::chrono::steady_clock::now();
    result.surface_volume_error_before = result.quality.volume_error_rel;
    result.surface_min_scaled_before = std::min(result.quality.gauss.min_scaled, result.quality.nodes.min_scaled);
    const SplineSurfaceFitResult sf = fit_boundary_to_surface(result.spline, result.layout, source, surface, volume, result.quality,
                                                              options.surface_above, options.refinement.above, kSurfaceWork,
                                                              options.improve_scaled_below);
    if (sf.free_control_points > 0) {
      say(log, "surface: ",
          sf.improved ? (sf.kept_state == SurfaceState::latest ? std::string("kept")
                                                               : "kept the state with the " + std::string(to_string(sf.kept_state)))
                      : "not kept (" + to_string(sf.rejected) + ")",
          ": boundary max ", sf.max_before, " -> ", sf.max_after, ", rms ", sf.rms_before, " -> ", sf.rms_after,
          " of the diagonal, ", sf.free_control_points, " free control points, ", sf.samples, " boundary points, ", sf.solves,
          " solves, ", sf.regions, " regional passes, ", sf.repair_rounds, " untangling rounds between the nodes, ", sf.work,
          " point evaluations, ", sf.seconds, " s");
      for (const RegionalPass& p : sf.passes)
        say(log, "regional pass at (", p.center.x(), ", ", p.center.y(), ", ", p.center.z(), "): ",
            p.kept_state != SurfaceState::none ? "kept (" + std::string(to_string(p.kept_state)) + ")"
                                               : "not kept (" + to_string(p.rejected) + ")",
            ": max in the region ",
            p.region_max_before, " -> ", p.region_max_after, ", boundary max ", p.max_after, ", rms ", p.rms_after, ", ",
            p.free_control_points, " free control points, ", p.extra_points, " points between the nodes in the check grid, ",
            p.solves, " solves, ", p.seconds, " s");
      result.surface = sf;
    }
    result.phase_seconds.surface = since(t);
  }
  const auto t = std::chrono::steady_clock::now();
  result.boundary = spline_boundary_error(result.spline, source, surface);
  result.phase_seconds.boundary = since(t);
  result.valid = result.quality.gauss.nonpositive + result.quality.nodes.nonpositive == 0 && result.quality.certificate.positive();
  result.boundary_within = options.max_boundary_error <= 0 || result.boundary.max_rel <= options.max_boundary_error;
  result.seconds = since(start);
  return result;
}

}  // namespace ballmap
