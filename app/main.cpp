// SPDX-License-Identifier: GPL-3.0-or-later
// ballmap command line: parses the subcommands with CLI11 and maps failures to the
// documented exit codes (0 ok, 2 bad input, 1 internal error, 3 did not converge).
#include <iostream>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>
#include <oneapi/tbb/global_control.h>

#include "ballmap/core/error.h"
#include "ballmap/examples/shapes.h"
#include "commands.h"

namespace {

// A number >= 0 (or > 0), named in the message as the user wrote it; CLI11's own NonNegativeNumber
// prints its range up to DBL_MAX in full.
CLI::Validator number_at_least_zero(bool strictly) {
  return CLI::Validator(
      [strictly](std::string& text) -> std::string {
        double v = 0;
        if (!CLI::detail::lexical_cast(text, v) || !(strictly ? v > 0 : v >= 0))
          return "must be a number " + std::string(strictly ? "> 0" : ">= 0") + ", got '" + text + "'";
        return {};
      },
      strictly ? "NUMBER > 0" : "NUMBER >= 0");
}
const CLI::Validator kNonNegative = number_at_least_zero(false), kPositive = number_at_least_zero(true);

void add_surface_options(CLI::App* cmd, ballmap::SurfaceMeshingOptions& surface) {
  cmd->add_option("--cell-size", surface.cell_size,
                  "for surface input: target tet size in input units (default: automatic)")
      ->check(kNonNegative);
  cmd->add_option("--target-vertices", surface.target_vertices,
                  "for surface input: approximate number of vertices wanted (overrides --cell-size)")
      ->check(kNonNegative);
  cmd->add_option("--feature-angle", surface.feature_angle,
                  "for surface input: edges sharper than this dihedral angle (degrees) are kept")
      ->check(CLI::Range(0.0, 180.0));
}

std::string example_list() {
  std::string s;
  for (const std::string& n : ballmap::example_names()) s += (s.empty() ? "" : ", ") + n;
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace ballmap::app;
  CLI::App app{
      "ballmap: volume-preserving maps of tetrahedral meshes onto the unit ball, for IGA preprocessing.\n"
      "Exit status: 0 ok, 2 bad input (the message names the file, the fault and an element), 1 internal error,\n"
      "3 did not converge (a valid input the method could not handle: OMT not converged, inverted tets or folded\n"
      "triangles left, det J > 0 not proved; one line says what was reached; the report is written, the ball mesh\n"
      "or spline only with --keep-unconverged)."};
  app.set_version_flag("--version", std::string("ballmap ") + BALLMAP_VERSION);
  app.require_subcommand(1);

  std::string in, out, example;
  double size = 0;
  bool json = false;
  ballmap::SurfaceMeshingOptions surface;

  CLI::App* check = app.add_subcommand("check", "check that IN is a valid topological ball and print a summary");
  check->add_option("IN", in, "input mesh")->required();
  add_surface_options(check, surface);

  CLI::App* info = app.add_subcommand("info", "print the summary of a valid mesh");
  info->add_option("IN", in, "input mesh")->required();
  info->add_flag("--json", json, "print the summary as JSON on stdout");
  add_surface_options(info, surface);

  CLI::App* convert = app.add_subcommand("convert", "check IN and write it as OUT (.mesh .vtu .msh)");
  convert->add_option("IN", in, "input mesh")->required();
  convert->add_option("OUT", out, "output mesh; the format follows the extension")->required();
  add_surface_options(convert, surface);

  CLI::App* make = app.add_subcommand("make-example", "mesh one of the built-in example shapes with CGAL Mesh_3");
  make->add_option("NAME", example, "shape: " + example_list())->required();
  make->add_option("-o,--output", out, "output mesh (.mesh .vtu .msh)")->required();
  make->add_option("--size", size, "target edge length (default: the shape's own)")->check(kPositive);

  MapCommand map_cmd;
  CLI::App* map = app.add_subcommand("map", "map IN onto the unit ball by the volume-preserving map (Alg. 1-4)");
  map->add_option("IN", map_cmd.in, "input mesh")->required();
  map->add_option("-o,--output", map_cmd.out, "the ball mesh (.vtu keeps the data arrays; .mesh, .msh)")->required();
  map->add_option("--report", map_cmd.report, "write the JSON report here");
  map->add_option("--svg", map_cmd.svg_dir, "write distortion histograms (harmonic vs OMT) into this folder");
  map->add_option("--morph", map_cmd.morph_frames, "write N morphing frames (source to ball) as a .pvd collection")
      ->check(kNonNegative);
  map->add_option("--sphere-method", map_cmd.sphere_method, "progressive (default: no squeezed thin parts), conformal (the paper's harmonic map, fast) or diffusion (the paper's Alg. 1 as written)")
      ->check(CLI::IsMember({"conformal", "progressive", "diffusion"}));
  auto add_omt_options = [](CLI::App* cmd, MapCommand& m) {
    cmd->add_option("--tolerance", m.tolerance, "OMT stop: max relative cell mass error (default 1e-6)")
        ->check(CLI::Range(1e-14, 1.0));
    cmd->add_option("--max-iterations", m.max_iterations, "OMT Newton iteration limit (default 100)")
        ->check(kPositive);
  };
  add_omt_options(map, map_cmd);
  map->add_flag("!--no-repair", map_cmd.repair, "skip the flip repair (flipfix/) of the ball map");
  map->add_flag("--keep-unconverged", map_cmd.keep_unconverged,
                "write the ball mesh (and --svg, --morph) even when the map did not converge (exit status 3)");
  add_surface_options(map, map_cmd.surface);

  CLI::App* repair = app.add_subcommand("repair", "remove the inverted tets of a ball mesh written by `map`");
  repair->add_option("BALL", in, "ball mesh with the point array 'source' (.vtu)")->required();
  repair->add_option("-o,--output", out, "repaired ball mesh (.vtu)")->required();
  bool keep_repair = false;
  repair->add_flag("--keep-unconverged", keep_repair,
                   "write the ball mesh even when inverted tets or folded triangles are left (exit status 3)");

  auto add_fit_options = [](CLI::App* cmd, FitCommand& fit) {
    cmd->add_option("--layout", fit.layout, "seven (default: inner cube and six shells, C0) or single (one patch, "
                                            "det J = 0 on the cube's 12 edges)")
        ->check(CLI::IsMember({"seven", "single"}));
    cmd->add_option("--degree", fit.degree, "spline degree")->capture_default_str()->check(CLI::Range(1, 6));
    cmd->add_option("--elements", fit.elements, "elements per patch direction")->capture_default_str()->check(CLI::Range(1, 64));
    cmd->add_option("--smoothing", fit.smoothing, "curvature penalty weight, relative to the model size")
        ->capture_default_str()
        ->check(kNonNegative);
    cmd->add_option("--local-smoothing", fit.local_smoothing,
                    "at most this many rounds raising the curvature penalty where the least-squares fit folds (0: none)")
        ->capture_default_str()
        ->check(CLI::Range(0, 12));
    cmd->add_option("--refine-above", fit.refine_above,
                    "seven patches: halve the knot spans under boundary elements farther than this fraction of the "
                    "diagonal from the surface (0: uniform knots)")
        ->capture_default_str()
        ->check(kNonNegative);
    cmd->add_option("--surface-above", fit.surface_above,
                    "pull the valid fit's boundary onto the input surface where it is farther than this fraction of "
                    "the diagonal, keeping det J > 0 (0: off)")
        ->capture_default_str()
        ->check(kNonNegative);
    cmd->add_option("--max-boundary-error", fit.max_boundary_error,
                    "did not converge (exit 3) where the spline's boundary stays farther than this fraction of the "
                    "diagonal from the input surface (0: not judged)")
        ->capture_default_str()
        ->check(kNonNegative);
    cmd->add_option("--refine-rounds", fit.refine_rounds, "at most this many refinement rounds")
        ->capture_default_str()
        ->check(CLI::Range(0, 8));
  };

  FitCommand fit_cmd;
  CLI::App* fit = app.add_subcommand("fit", "fit a B-spline volume to the inverse of a ball map (ball -> solid)");
  fit->add_option("BALL", fit_cmd.in, "ball mesh written by `map` (.vtu with point array 'source')")->required();
  fit->add_option("-o,--output", fit_cmd.out, "the spline as G+Smo XML")->required();
  fit->add_option("--mfem", fit_cmd.mfem, "also write an MFEM NURBS mesh (v1.0, patches)");
  fit->add_option("--vts", fit_cmd.vts, "also write ParaView files: this .pvd with per-patch .vts (detJ, scaled_jacobian, error: distance to the fitted map over the diagonal)");
  fit->add_option("--json", fit_cmd.json, "also write the spline as JSON (knots, degrees, control points, topology)");
  fit->add_option("--vdb", fit_cmd.vdb, "also write the sampled inverse map (ball -> solid, 65³ nodes over [-1,1]³, "
                                       "active in the ball) as an OpenVDB Vec3DGrid 'inverse_map'");
  fit->add_option("--map", fit_cmd.map, "the map to fit: omt (default, the ball mesh's points) or harmonic (its point "
                                       "array 'harmonic': the map before OMT, for comparison)")
      ->check(CLI::IsMember({"omt", "harmonic"}));
  fit->add_option("--report", fit_cmd.report, "write the JSON report (fit quality and accuracy) here");
  fit->add_option("--iga-check", fit_cmd.iga_levels, "also run iga-check with this many levels (>= 2)")
      ->check(CLI::Range(2, 6));
  fit->add_option("--knot-lines", fit_cmd.knot_lines,
                  "seven patches: fit on the knot lines of this earlier fit report (its fit.knot_lines) instead of "
                  "refining, e.g. to compare two maps on the same control points");
  fit->add_flag("--keep-unconverged", fit_cmd.keep_unconverged,
                "write the spline files even when det J > 0 is not proved on every element (exit status 3; no "
                "iga-check)");
  add_fit_options(fit, fit_cmd);

  int iga_levels = 3;
  CLI::App* iga = app.add_subcommand("iga-check", "solve a manufactured Poisson problem on a spline volume under "
                                                  "h-refinement and print the L2 and H1 errors and rates");
  iga->add_option("SPLINE", in, "G+Smo XML spline volume (as written by `fit`)")->required();
  iga->add_option("--levels", iga_levels, "refinement levels (default 3)")->check(CLI::Range(2, 6));
  iga->add_option("--report", out, "write the errors and rates as JSON here");

  RunCommand run_cmd;
  run_cmd.fit.iga_levels = 3;
  CLI::App* run = app.add_subcommand("run", "check, map, repair, fit, iga-check and export everything into DIR");
  run->add_option("IN", run_cmd.map.in, "input mesh")->required();
  run->add_option("-o,--output", run_cmd.dir, "output folder")->required();
  run->add_option("--iga-levels", run_cmd.fit.iga_levels, "iga-check levels (default 3; 0 skips it)")
      ->check(CLI::Range(0, 6));
  add_omt_options(run, run_cmd.map);
  run->add_flag("--keep-unconverged", run_cmd.map.keep_unconverged,
                "write the files of the stage that did not converge (map: ball.vtu, distortion.svg; fit: the spline "
                "files) and stop there (exit status 3)");
  add_fit_options(run, run_cmd.fit);
  add_surface_options(run, run_cmd.map.surface);

  int threads = 0;
  app.add_option("--threads", threads, "worker threads (default: all cores)")->check(kNonNegative);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kExitOk : kExitBadInput;
  }

  std::unique_ptr<tbb::global_control> thread_limit;
  if (threads > 0)
    thread_limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, threads);

  try {
    if (*map) return run_map(map_cmd);
    if (*repair) return run_repair(in, out, keep_repair);
    if (*fit) return run_fit(fit_cmd);
    if (*iga) return run_iga_check(in, iga_levels, out);
    if (*run) {
      if (run_cmd.fit.iga_levels == 1) throw ballmap::InputError("", "--iga-levels must be 0 or >= 2");
      run_cmd.fit.keep_unconverged = run_cmd.map.keep_unconverged;
      return run_pipeline(run_cmd);
    }
    if (*check) return run_check(in, surface);
    if (*info) return run_info(in, surface, json);
    if (*convert) return run_convert(in, out, surface);
    if (*make) return run_make_example(example, out, size);
  } catch (const ballmap::InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    // Bad input is InputError alone: a library's std::invalid_argument (a violated precondition)
    // on an input that passed the checks is a bug, not the user's file.
    std::cerr << "internal error: " << e.what() << "\n";
    return kExitInternal;
  }
  return kExitInternal;
}
