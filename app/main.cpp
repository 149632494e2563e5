// SPDX-License-Identifier: GPL-3.0-or-later
// ballmap command line: parses the subcommands with CLI11 and maps failures to the
// documented exit codes (0 ok, 2 bad input, 1 internal error).
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>

#include "ballmap/core/error.h"
#include "ballmap/examples/shapes.h"
#include "commands.h"

namespace {

void add_surface_options(CLI::App* cmd, ballmap::SurfaceMeshingOptions& surface) {
  cmd->add_option("--cell-size", surface.cell_size,
                  "for surface input: target tet size in input units (default: automatic)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--target-vertices", surface.target_vertices,
                  "for surface input: approximate number of vertices wanted (overrides --cell-size)")
      ->check(CLI::NonNegativeNumber);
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
      "Exit status: 0 ok, 2 bad input (the message names the file, the fault and an element), 1 internal error."};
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
  make->add_option("--size", size, "target edge length (default: the shape's own)")->check(CLI::PositiveNumber);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kExitOk : kExitBadInput;
  }

  try {
    if (*check) return run_check(in, surface);
    if (*info) return run_info(in, surface, json);
    if (*convert) return run_convert(in, out, surface);
    if (*make) return run_make_example(example, out, size);
  } catch (const ballmap::InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "internal error: " << e.what() << "\n";
    return kExitInternal;
  }
  return kExitInternal;
}
