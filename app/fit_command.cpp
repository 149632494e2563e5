// SPDX-License-Identifier: GPL-3.0-or-later
// `ballmap fit`, `ballmap iga-check` and `ballmap run`: the spline volume of the inverse map, its
// verification by an isoparametric Poisson solve, and the whole pipeline into one folder.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "ballmap/core/error.h"
#include "ballmap/fit/ball_locator.h"
#include "ballmap/fit/boundary_error.h"
#include "ballmap/fit/cubed_sphere.h"
#include "ballmap/fit/fit_spline.h"
#include "ballmap/fit/iga_poisson.h"
#include "ballmap/fit/spline_fit.h"
#include "ballmap/fit/spline_quality.h"
#include "ballmap/fit/spline_untangle.h"
#include "ballmap/fit/surface_fit.h"
#include "ballmap/io/gismo_xml.h"
#include "ballmap/io/mfem_nurbs.h"
#include "ballmap/io/spline_json.h"
#include "ballmap/io/spline_vts.h"
#include "ballmap/io/vdb_writer.h"
#include "commands.h"
#include "map_report.h"

namespace ballmap::app {

namespace {

// The report's list of why no surface state was kept, one line each.
nlohmann::json rejections(const std::vector<SurfaceRejection>& list) {
  nlohmann::json lines = nlohmann::json::array();
  for (const SurfaceRejection& r : list) lines.push_back(to_string(r));
  return lines;
}

BallLayout parse_layout(const std::string& name) {
  if (name == "seven") return BallLayout::seven;
  if (name == "single") return BallLayout::single;
  throw InputError("", "--layout must be 'seven' or 'single', not '" + name + "'");
}

nlohmann::json iga_to_json(const IgaCheck& c) {
  return {{"levels", c.l2_errors.size()}, {"elements", c.elements},   {"dofs", c.dofs},
          {"l2_errors", c.l2_errors},     {"h1_errors", c.h1_errors}, {"l2_rates", c.l2_rates},
          {"h1_rates", c.h1_rates},       {"solvers", c.solvers},     {"cg_iterations", c.cg_iterations},
          {"level_seconds", c.level_seconds}, {"seconds", c.seconds}};
}

// About 6 KB per function of iga-check's finest level (CSR stiffness with (2p+1)³ entries per
// row, the V-cycle's levels), measured 1.66 GB for 279k functions at p = 3: 2M is ~12 GB.
constexpr double kMaxIgaFunctions = 2e6;

// Refuses an iga-check whose finest level would not fit in memory.
void check_iga_size(const Multipatch& geometry, int levels) {
  const double functions = iga_finest_functions(geometry, levels);
  if (functions > kMaxIgaFunctions)
    throw InputError("", "iga-check with " + std::to_string(levels) + " levels would solve for about " +
                             std::to_string(static_cast<long>(functions)) + " functions at the finest level (~" +
                             std::to_string(static_cast<int>(functions * 6e3 / 1e9)) +
                             " GB; the limit is 2M): use fewer levels or a spline with fewer elements");
}

void print_iga(const IgaCheck& c) {
  std::cerr << "[iga-check   ] level  elements     dofs   L2 error  rate    H1 error  rate  solver  CG it       s\n";
  for (size_t k = 0; k < c.l2_errors.size(); ++k) {
    char line[160];
    if (k == 0)
      std::snprintf(line, sizeof line, "[iga-check   ] %5zu %9d %8d  %.3e   -     %.3e   -", k, c.elements[k], c.dofs[k],
                    c.l2_errors[k], c.h1_errors[k]);
    else
      std::snprintf(line, sizeof line, "[iga-check   ] %5zu %9d %8d  %.3e  %4.2f   %.3e  %4.2f", k, c.elements[k],
                    c.dofs[k], c.l2_errors[k], c.l2_rates[k - 1], c.h1_errors[k], c.h1_rates[k - 1]);
    char solver[64];
    std::snprintf(solver, sizeof solver, "  %-7s %5d %7.1f", c.solvers[k].c_str(), c.cg_iterations[k], c.level_seconds[k]);
    std::cerr << line << solver << "\n";
  }
}

// The inverse map ball -> solid sampled at the nodes of a uniform n³ grid over [-1,1]³, active
// (and evaluated, by inverse_map_at as the fit's samples) inside the unit ball, zero outside.
SampledVectorField sampled_inverse_map(const BallLocator& ball, const RowMatrixX3d& source, int n) {
  SampledVectorField f;
  f.origin = Eigen::Vector3d::Constant(-1);
  f.voxel_size = 2.0 / (n - 1);
  f.dims = {n, n, n};
  const long nodes = static_cast<long>(n) * n * n;
  f.active.resize(nodes);
  std::vector<long> inside;
  for (int k = 0, r = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i, ++r)
        if ((f.active[r] = (f.origin + f.voxel_size * Eigen::Vector3d(i, j, k)).squaredNorm() <= 1)) inside.push_back(r);
  RowMatrixX3d X(inside.size(), 3);
  for (size_t m = 0; m < inside.size(); ++m) {
    const long r = inside[m];
    X.row(m) = (f.origin + f.voxel_size * Eigen::Vector3d(r % n, r / n % n, r / (static_cast<long>(n) * n))).transpose();
  }
  const RowMatrixX3d Y = inverse_map_at(ball, source, X);
  f.values.assign(nodes, Eigen::Vector3d::Zero());
  for (size_t m = 0; m < inside.size(); ++m) f.values[inside[m]] = Y.row(m).transpose();
  return f;
}

// The fit.knot_lines object of a report written by `fit --report` (or `run`).
CubedSphereKnots read_knot_lines(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot be read");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path, std::string("is not JSON: ") + e.what());
  }
  const nlohmann::json* k = j.contains("fit") ? &j["fit"] : &j;
  if (!k->contains("knot_lines") || !(*k)["knot_lines"].is_object())
    throw InputError(path, "has no fit.knot_lines (written by `ballmap fit --report` with the seven-patch layout)");
  CubedSphereKnots knots;
  try {
    const nlohmann::json& lines = (*k)["knot_lines"];
    knots.axes = lines.at("axes").get<std::array<std::vector<double>, 3>>();
    knots.radial = lines.at("radial").get<std::vector<double>>();
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path, std::string("fit.knot_lines needs 'axes' (three lists) and 'radial': ") + e.what());
  }
  return knots;
}

// The report of a fit ("fit", and "iga_check" when asked) and whether it is a valid IGA geometry;
// if not, what it reached, naming the ball mesh.
struct FitOutcome {
  nlohmann::json report;
  bool converged = false;
  std::string reason;
};

// Fits, measures and exports: the spline files only if the fit converged or cmd.keep_unconverged,
// iga-check only on a converged fit.
FitOutcome fit_and_export(const FitCommand& cmd) {
  const auto start = std::chrono::steady_clock::now();
  BallMeshFile b = load_ball_mesh(cmd.in);
  if (cmd.map == "harmonic") {  // the paper's promised study: fit the harmonic map instead of the OMT map
    const auto h = std::find_if(b.file.point_data.begin(), b.file.point_data.end(),
                                [](const DataArray& a) { return a.name == "harmonic" && a.values.cols() == 3; });
    if (h == b.file.point_data.end())
      throw InputError(cmd.in, "has no 3-component point array 'harmonic' (written by `ballmap map`) for --map harmonic");
    b.file.mesh.V = h->values;
  }
  if (cmd.degree < 1 || cmd.elements < 1) throw InputError("", "--degree and --elements must be >= 1");
  SplineFitOptions options;
  options.fit.layout = parse_layout(cmd.layout);
  options.fit.degree = cmd.degree;
  options.fit.elements = cmd.elements;
  options.fit.smoothing = cmd.smoothing;
  options.local_smoothing.rounds = cmd.local_smoothing;
  options.refinement.above = cmd.refine_above;
  options.refinement.rounds = cmd.refine_rounds;
  options.refinement.iga_levels = cmd.iga_levels;
  options.refinement.max_iga_functions = kMaxIgaFunctions;
  options.surface_above = cmd.surface_above;
  options.max_boundary_error = cmd.max_boundary_error;
  // The sizes iga-check will solve, before any work or output.
  if (cmd.iga_levels > 0) check_iga_size(ball_layout(options.fit.layout, cmd.degree, cmd.elements), cmd.iga_levels);
  if (!cmd.knot_lines.empty()) {
    if (options.fit.layout != BallLayout::seven) throw InputError(cmd.knot_lines, "--knot-lines needs --layout seven");
    options.knot_lines = read_knot_lines(cmd.knot_lines);
    Multipatch given;
    try {
      given = cubed_sphere_ball(cmd.degree, *options.knot_lines);
    } catch (const std::invalid_argument& e) {
      throw InputError(cmd.knot_lines, std::string("fit.knot_lines: ") + e.what());
    }
    if (cmd.iga_levels > 0) check_iga_size(given, cmd.iga_levels);
  }
  const double diagonal = (b.input.colwise().maxCoeff() - b.input.colwise().minCoeff()).norm();
  const SplineFitResult r = fit_spline(b.file.mesh, b.input, options, [](const std::string& line) {
    std::cerr << "[fit         ] " << line << "\n";
  });
  const Multipatch& spline = r.spline;
  const SplineQuality& q = r.quality;
  const PatchPoint& worst = q.gauss.min_scaled <= q.nodes.min_scaled ? q.gauss.min_scaled_at : q.nodes.min_scaled_at;
  const BoundaryError& e = r.boundary;
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  nlohmann::json untangle = nullptr, certificate_repair = nullptr, improve = nullptr, surface_fit = nullptr;
  if (r.untangle) {
    const SplineUntangleResult& u = *r.untangle;
    untangle = {{"nonpositive_before", r.untangle_points_before}, {"nonpositive_after", r.untangle_points_after},
                {"success", u.success},         {"active_set_updates", u.active_set_updates},
                {"active_points", u.active_points}, {"lbfgs_iterations", u.lbfgs_iterations},
                {"rounds", u.rounds},           {"free_control_points", u.free_control_points},
                {"boundary_control_points_moved", u.boundary_moved}, {"boundary_max_move_rel", u.boundary_max_move / diagonal},
                {"work", u.work}, {"seconds", u.seconds}};
  }
  if (r.certificate_repair) {
    const CertificateRepairResult& c = *r.certificate_repair;
    certificate_repair = {{"rounds", c.rounds}, {"negative_elements_before", c.negative_before},
                          {"negative_elements_after", c.negative_after}, {"work", c.work}, {"seconds", c.seconds}};
  }
  if (r.improve) {
    const SplineImproveResult& i = *r.improve;
    improve = {{"kept", i.improved},
               {"min_volume_ratio_before", i.min_det_before}, {"min_volume_ratio_after", i.min_det_after},
               {"min_scaled_jacobian_before", i.min_scaled_before}, {"min_scaled_jacobian_tried", i.min_scaled_after},
               {"free_control_points", i.free_control_points}, {"active_points", i.active_points},
               {"boundary_moved", i.boundary_moved}, {"boundary_max_move", i.boundary_max_move},
               {"solves", i.solves}, {"work", i.work}, {"seconds", i.seconds}};
  }
  if (r.surface) {
    const SplineSurfaceFitResult& sf = *r.surface;
    nlohmann::json passes = nlohmann::json::array();
    for (const RegionalPass& p : sf.passes)
      passes.push_back({{"center", {p.center.x(), p.center.y(), p.center.z()}}, {"kept", p.kept_state != SurfaceState::none}, {"kept_state", to_string(p.kept_state)}, {"rejected", rejections(p.rejected)},
                        {"region_max_error_rel_before", p.region_max_before}, {"region_max_error_rel_tried", p.region_max_after},
                        {"boundary_max_error_rel_tried", p.max_after}, {"boundary_rms_error_rel_tried", p.rms_after},
                        {"free_control_points", p.free_control_points}, {"extra_check_points", p.extra_points},
                        {"solves", p.solves}, {"seconds", p.seconds}});
    surface_fit = {{"kept", sf.improved}, {"kept_state", to_string(sf.kept_state)}, {"rejected", rejections(sf.rejected)}, {"regional_passes", passes},
                   {"boundary_max_error_rel_before", sf.max_before}, {"boundary_max_error_rel_tried", sf.max_after},
                   {"boundary_rms_error_rel_before", sf.rms_before}, {"boundary_rms_error_rel_tried", sf.rms_after},
                   {"volume_error_rel_before", r.surface_volume_error_before}, {"min_scaled_jacobian_before", r.surface_min_scaled_before},
                   {"free_control_points", sf.free_control_points}, {"boundary_points", sf.samples},
                   {"active_points", sf.active_points}, {"solves", sf.solves}, {"regions", sf.regions}, {"repair_rounds", sf.repair_rounds},
                   {"work", sf.work}, {"seconds", sf.seconds}};
  }
  nlohmann::json j = {{"map", cmd.map},
                      {"layout", cmd.layout},
                      {"degree", cmd.degree},
                      {"elements", cmd.elements},
                      {"knot_lines", options.fit.layout == BallLayout::seven
                                         ? nlohmann::json{{"axes", r.knots.axes}, {"radial", r.knots.radial}}
                                         : nlohmann::json(nullptr)},
                      {"refinement_max_errors_rel", r.refinement_max_errors},
                      {"refinement_dropped", r.refinement_dropped},
                      {"patches", spline.patches.size()},
                      {"smoothing", r.smoothing},
                      {"smoothing_tried", r.smoothing_tried},
                      {"local_smoothing_rounds", r.local_smoothing_rounds},
                      {"control_points", r.stats.control_points},
                      {"samples", r.stats.samples},
                      {"samples_outside_ball_mesh", r.stats.outside},
                      {"sample_rms_error_rel", r.stats.rms_residual_rel},
                      {"sample_max_error_rel", r.stats.max_residual_rel},
                      {"min_det_j", std::min(q.gauss.min_det, q.nodes.min_det)},
                      {"min_scaled_jacobian", std::min(q.gauss.min_scaled, q.nodes.min_scaled)},
                      {"mean_scaled_jacobian", q.gauss.mean_scaled},
                      {"p1_scaled_jacobian", q.gauss.p1_scaled},
                      {"min_scaled_jacobian_at",
                       {{"patch", worst.patch}, {"uvw", {worst.uvw.x(), worst.uvw.y(), worst.uvw.z()}}}},
                      {"nonpositive_jacobian_points", q.gauss.nonpositive + q.nodes.nonpositive},
                      {"jacobian_points", q.gauss.points + q.nodes.points},
                      {"jacobian_certificate",
                       {{"elements", q.certificate.elements},
                        {"certified", q.certificate.certified},
                        {"negative", q.certificate.negative},
                        {"uncertain", q.certificate.uncertain},
                        {"min_det_j_lower_bound", q.certificate.lower_bound}}},
                      {"det_j_ratio_cv", q.det_ratio_cv},
                      {"boundary_rms_error_rel", e.rms_rel},
                      {"boundary_max_error_rel", e.max_rel},
                      {"boundary_samples", e.samples},
                      {"boundary_max_error_at",
                       {{"patch", e.max_side.patch},
                        {"side", side_name(e.max_side.side)},
                        {"uvw", {e.max_uvw.x(), e.max_uvw.y(), e.max_uvw.z()}},
                        {"point", {e.max_point.x(), e.max_point.y(), e.max_point.z()}}}},
                      {"volume_error_rel", q.volume_error_rel},
                      {"untangle", untangle},
                      {"certificate_repair", certificate_repair},
                      {"improve", improve},
                      {"surface", surface_fit},
                      {"phase_seconds",
                       {{"refinement", r.phase_seconds.refinement},
                        {"least_squares", r.phase_seconds.least_squares},
                        {"untangling", r.phase_seconds.untangling},
                        {"quality", r.phase_seconds.quality},
                        {"surface", r.phase_seconds.surface},
                        {"boundary", r.phase_seconds.boundary}}},
                      {"seconds", seconds}};
  char line[256];
  std::snprintf(line, sizeof line,
                "[fit         ] %zu patches, %d control points, min det J %.3e, min scaled Jacobian %.3f, boundary "
                "error rms %.3e max %.3e (of the diagonal), volume error %.2e, %.2f s",
                spline.patches.size(), r.stats.control_points, j["min_det_j"].get<double>(),
                j["min_scaled_jacobian"].get<double>(), e.rms_rel, e.max_rel, q.volume_error_rel, seconds);
  std::cerr << line << "\n";
  std::snprintf(line, sizeof line,
                "[fit         ] scaled Jacobian: mean %.3f, 1st percentile %.3f (Gauss points), min %.3f at patch %d, "
                "(u,v,w) = (%.3f, %.3f, %.3f)",
                q.gauss.mean_scaled, q.gauss.p1_scaled, j["min_scaled_jacobian"].get<double>(), worst.patch, worst.uvw.x(),
                worst.uvw.y(), worst.uvw.z());
  std::cerr << line << "\n";
  std::snprintf(line, sizeof line,
                "[fit         ] the boundary max error is at patch %d, side %s, (u,v,w) = (%.3f, %.3f, %.3f): spline point "
                "(%.4g, %.4g, %.4g)",
                e.max_side.patch, side_name(e.max_side.side).c_str(), e.max_uvw.x(), e.max_uvw.y(), e.max_uvw.z(),
                e.max_point.x(), e.max_point.y(), e.max_point.z());
  std::cerr << line << "\n";
  std::cerr << "[fit         ] det J certificate: positive proved on " << q.certificate.certified << " of "
            << q.certificate.elements << " elements (" << q.certificate.negative << " negative, " << q.certificate.uncertain
            << " uncertain), det J >= " << q.certificate.lower_bound << "\n";
  // Converged: a valid IGA geometry (det J > 0 at every check point and proved on every element)
  // whose boundary is within --max-boundary-error of the input surface.
  FitOutcome outcome;
  outcome.converged = r.valid && r.boundary_within;
  j["converged"] = outcome.converged;
  j["max_boundary_error_rel"] = cmd.max_boundary_error;
  j["boundary_within"] = r.boundary_within;
  if (r.valid && !r.boundary_within) {
    std::ostringstream s;
    s << "the spline's boundary is up to " << e.max_rel << " of the diagonal from the input surface (limit "
      << cmd.max_boundary_error << ", --max-boundary-error) at the spline point (" << e.max_point.x() << ", "
      << e.max_point.y() << ", " << e.max_point.z() << "); det J > 0 is proved on every element";
    j["not_converged"] = s.str();
    outcome.reason = cmd.in + ": " + s.str();
  } else if (!outcome.converged) {
    std::ostringstream s;
    s << "the fit left det J <= 0 at " << j["nonpositive_jacobian_points"].get<long>() << " of "
      << j["jacobian_points"].get<long>() << " check points, det J > 0 proved on " << q.certificate.certified << " of "
      << q.certificate.elements << " elements (" << q.certificate.negative << " negative, " << q.certificate.uncertain
      << " uncertain), smoothing tried up to " << *std::max_element(r.smoothing_tried.begin(), r.smoothing_tried.end())
      << " (smallest det J " << q.certificate.min_det << " at patch " << q.certificate.min_patch << ", (u,v,w) = (" << q.certificate.min_uvw.x() << ", "
      << q.certificate.min_uvw.y() << ", " << q.certificate.min_uvw.z() << "))";
    j["not_converged"] = s.str();
    outcome.reason = cmd.in + ": " + s.str();
  }
  outcome.report = {{"fit", j}};
  if (!outcome.converged && !cmd.keep_unconverged) return outcome;

  write_gismo_xml(cmd.out, spline);
  std::cerr << "wrote " << cmd.out << "\n";
  if (!cmd.mfem.empty()) {
    write_mfem_nurbs(cmd.mfem, spline);
    std::cerr << "wrote " << cmd.mfem << "\n";
  }
  // The ball mesh's point location, built once for the --vts error and the --vdb samples.
  const std::unique_ptr<BallLocator> locator =
      cmd.vts.empty() && cmd.vdb.empty() ? nullptr : std::make_unique<BallLocator>(b.file.mesh);
  if (!cmd.vts.empty()) {
    std::filesystem::create_directories(std::filesystem::path(cmd.vts).parent_path().empty()
                                            ? std::filesystem::path(".")
                                            : std::filesystem::path(cmd.vts).parent_path());
    // error: the distance from the spline to the map it fits, over the bounding-box diagonal.
    SplineVtsOptions vts;
    vts.error = [&](int patch, const RowMatrixX3d& uvw, const RowMatrixX3d& x) {
      RowMatrixX3d ball_points(uvw.rows(), 3);
      for (Eigen::Index s = 0; s < uvw.rows(); ++s)
        ball_points.row(s) = ball_layout_map(options.fit.layout, patch, uvw.row(s).transpose()).transpose();
      const RowMatrixX3d y = inverse_map_at(*locator, b.input, ball_points);
      std::vector<double> e(uvw.rows());
      for (Eigen::Index s = 0; s < uvw.rows(); ++s) e[s] = (x.row(s) - y.row(s)).norm() / diagonal;
      return e;
    };
    write_spline_vts(cmd.vts, spline, vts);
    std::cerr << "wrote " << cmd.vts << "\n";
  }
  if (!cmd.vdb.empty()) {
    write_vdb_vector_grid(cmd.vdb, "inverse_map", sampled_inverse_map(*locator, b.input, 65));
    std::cerr << "wrote " << cmd.vdb << "\n";
  }
  if (!cmd.json.empty()) {
    write_spline_json(cmd.json, spline);
    std::cerr << "wrote " << cmd.json << "\n";
  }
  if (outcome.converged && cmd.iga_levels > 0) {
    const IgaCheck c = iga_check(spline, cmd.iga_levels);
    print_iga(c);
    outcome.report["iga_check"] = iga_to_json(c);
  }
  return outcome;
}

}  // namespace

int run_fit(const FitCommand& cmd) {
  const FitOutcome f = fit_and_export(cmd);
  if (!cmd.report.empty()) write_report(cmd.report, f.report);
  if (!f.converged) {
    print_not_converged(f.reason);
    return kExitNotConverged;
  }
  return kExitOk;
}

int run_iga_check(const std::string& in, int levels, const std::string& report) {
  if (levels < 2) throw InputError("", "--levels must be >= 2 (a rate needs two levels)");
  const Multipatch geometry = read_gismo_xml(in);
  check_iga_size(geometry, levels);
  std::cerr << "[iga-check   ] " << in << ": " << geometry.patches.size() << " patches, " << element_count(geometry)
            << " elements; -Δu = f with u = e^x sin(y + z) (rescaled to the bounding box)\n";
  const IgaCheck c = iga_check(geometry, levels);
  print_iga(c);
  if (!report.empty()) write_report(report, {{"iga_check", iga_to_json(c)}});
  return kExitOk;
}

int run_pipeline(RunCommand cmd) {
  const std::filesystem::path dir(cmd.dir);
  std::filesystem::create_directories(dir);
  cmd.map.out = (dir / "ball.vtu").string();
  cmd.map.report = (dir / "report.json").string();
  cmd.map.svg_dir = cmd.dir;
  if (const int code = run_map(cmd.map); code != kExitOk) return code;
  cmd.fit.in = cmd.map.out;
  cmd.fit.out = (dir / "spline.xml").string();
  cmd.fit.mfem = (dir / "spline-mfem.mesh").string();
  cmd.fit.vts = (dir / "spline.pvd").string();
  cmd.fit.json = (dir / "spline.json").string();
  const FitOutcome fit = fit_and_export(cmd.fit);
  std::ifstream in(cmd.map.report);
  nlohmann::json report = nlohmann::json::parse(in);
  report.update(fit.report);
  write_report(cmd.map.report, report);
  if (!fit.converged) {
    print_not_converged(fit.reason);
    return kExitNotConverged;
  }
  return kExitOk;
}

}  // namespace ballmap::app
