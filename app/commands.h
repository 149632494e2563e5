// SPDX-License-Identifier: GPL-3.0-or-later
// The ballmap subcommands, each a function from parsed options to an exit status;
// main.cpp wires them to CLI11 and maps exceptions to exit codes.
#pragma once

#include <string>

#include "ballmap/fit/fit_spline.h"
#include "ballmap/io/mesh_file.h"
#include "ballmap/io/mesh_io.h"

namespace ballmap::app {

// Exit statuses, as documented in the README and --help. kExitNotConverged: a valid input the
// method could not handle (OMT not converged, inverted tets or folded triangles left after the
// flip repair, a spline whose det J > 0 is not proved).
inline constexpr int kExitOk = 0, kExitInternal = 1, kExitBadInput = 2, kExitNotConverged = 3;

// The one line on stderr of a result that did not converge: "ballmap: did not converge: WHAT".
void print_not_converged(const std::string& what);

// Reads a mesh in any supported format, runs check_mesh() on it and carries its
// point data through the repairs; once the mesh is accepted, prints the reader's notes
// and the check's warnings to stderr. Throws InputError on bad input.
MeshFile load_checked_mesh(const std::string& path, const SurfaceMeshingOptions& surface);

int run_check(const std::string& in, const SurfaceMeshingOptions& surface);
int run_info(const std::string& in, const SurfaceMeshingOptions& surface, bool json);
int run_convert(const std::string& in, const std::string& out, const SurfaceMeshingOptions& surface);
int run_make_example(const std::string& name, const std::string& out, double size);

// `ballmap map`: the volume-preserving map of IN onto the unit ball, written as a .vtu
// (ball points; point data source, harmonic; cell data log_volume_ratio, inverted), with
// optional JSON report, SVG distortion histograms (harmonic vs OMT) and morphing frames.
struct MapCommand {
  std::string in, out, report, svg_dir;
  int morph_frames = 0;
  std::string sphere_method = "progressive";
  double tolerance = 1e-6;
  int max_iterations = 100;
  bool repair = true;  // run flipfix/ on the ball map
  // Write the ball mesh (and the SVG, morph frames) even when the map did not converge.
  bool keep_unconverged = false;
  SurfaceMeshingOptions surface;
};
// Returns kExitNotConverged, after writing the report (if asked) but no ball mesh unless
// keep_unconverged, when OMT did not converge or the flip repair left inverted tets or folded
// boundary triangles (with repair off, only OMT counts).
int run_map(const MapCommand& cmd);

// A ball mesh written by `map`: the file (ball positions, tets, point data), its point array
// "source" (the input coordinates) and the solid it describes, normalized (volume 4π/3).
struct BallMeshFile {
  MeshFile file;
  RowMatrixX3d input;
  TetMesh source;
};
// Reads in and checks the solid of its "source" array. Throws InputError when the array is
// missing or the solid is not a valid ball mesh written by `map`.
BallMeshFile load_ball_mesh(const std::string& in);

// `ballmap repair BALL.vtu -o OUT.vtu`: flip repair of a ball mesh written by `map`
// (its point array "source" gives the reference tets). Returns kExitNotConverged, writing OUT
// only if keep_unconverged, when inverted tets or folded boundary triangles are left.
int run_repair(const std::string& in, const std::string& out, bool keep_unconverged);

// `ballmap fit BALL.vtu -o SPLINE.xml`: the B-spline volume of the inverse map (fit/), its
// quality and accuracy, written as G+Smo XML and optionally MFEM, ParaView and JSON.
struct FitCommand {
  std::string in, out, mfem, vts, json, vdb, report;
  std::string layout = "seven";
  std::string map = "omt";  // the ball positions fitted: "omt" (the points) or "harmonic" (point array)
  // The library's defaults (SplineFitOptions).
  int degree = SplineFitOptions{}.fit.degree, elements = SplineFitOptions{}.fit.elements;
  double smoothing = SplineFitOptions{}.fit.smoothing;
  int local_smoothing = SplineFitOptions{}.local_smoothing.rounds;  // rounds of local smoothing where the fit folds
  // Seven-patch layout: refine the knot lines under boundary elements farther than this (over the
  // diagonal) from the input surface, at most refine_rounds times (0: uniform knots).
  double refine_above = SplineFitOptions{}.refinement.above;
  int refine_rounds = SplineFitOptions{}.refinement.rounds;
  // Pull the valid fit's boundary onto the input surface where it is farther than this (over the
  // diagonal) from it (fit_boundary_to_surface; 0: off).
  double surface_above = SplineFitOptions{}.surface_above;
  // Fail (not converged) where the boundary stays farther than this (over the diagonal) from the
  // input surface (0: not judged).
  double max_boundary_error = SplineFitOptions{}.max_boundary_error;
  std::string knot_lines;  // a fit report whose fit.knot_lines to use instead (no refinement)
  int iga_levels = 0;  // > 0: also run iga-check with this many levels and add it to the report
  // Write the spline files even when det J > 0 is not proved on every element (no iga-check then).
  bool keep_unconverged = false;
};
// Returns kExitNotConverged, after writing the report (if asked) but no spline file unless
// keep_unconverged, when the fit is left with det J <= 0 at a check point, det J > 0 is not
// proved on every element, or its boundary is farther than max_boundary_error from the surface.
int run_fit(const FitCommand& cmd);

// `ballmap iga-check SPLINE.xml`: the manufactured Poisson problem under h-refinement.
int run_iga_check(const std::string& in, int levels, const std::string& report);

// `ballmap run IN -o DIR`: check, map, repair, fit, iga-check and every export into DIR; stops
// with kExitNotConverged at the stage (map or fit) that did not converge, after its report.
struct RunCommand {
  MapCommand map;
  FitCommand fit;
  std::string dir;
};
int run_pipeline(RunCommand cmd);

}  // namespace ballmap::app
