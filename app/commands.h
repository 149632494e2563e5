// SPDX-License-Identifier: GPL-3.0-or-later
// The ballmap subcommands, each a function from parsed options to an exit status;
// main.cpp wires them to CLI11 and maps exceptions to exit codes.
#pragma once

#include <string>

#include "ballmap/io/mesh_file.h"
#include "ballmap/io/mesh_io.h"

namespace ballmap::app {

// Exit statuses, as documented in the README and --help.
inline constexpr int kExitOk = 0, kExitInternal = 1, kExitBadInput = 2;

// Reads a mesh in any supported format, runs check_mesh() on it and carries its
// point data through the repairs; once the mesh is accepted, prints the reader's notes
// and the check's warnings to stderr. Throws InputError on bad input.
MeshFile load_checked_mesh(const std::string& path, const SurfaceMeshingOptions& surface);

int run_check(const std::string& in, const SurfaceMeshingOptions& surface);
int run_info(const std::string& in, const SurfaceMeshingOptions& surface, bool json);
int run_convert(const std::string& in, const std::string& out, const SurfaceMeshingOptions& surface);
int run_make_example(const std::string& name, const std::string& out, double size);

}  // namespace ballmap::app
