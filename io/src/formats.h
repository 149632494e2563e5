// SPDX-License-Identifier: GPL-3.0-or-later
// The per-format readers and writers behind read_mesh()/write_mesh(); internal to io/.
// Each throws InputError (file, fault, element) on bad input.
#pragma once

#include <string>

#include "ballmap/io/mesh_file.h"
#include "ballmap/io/mesh_io.h"

namespace ballmap::detail {

MeshFile read_medit(const std::string& path);       // .mesh (ASCII) and .meshb (binary)
void write_medit(const std::string& path, const MeshFile& file);  // ASCII .mesh
MeshFile read_gmsh(const std::string& path);        // .msh 2.2 and 4.1, ASCII and binary
void write_gmsh41(const std::string& path, const MeshFile& file); // .msh 4.1 ASCII
MeshFile read_tetgen(const std::string& path);      // .node/.ele pair, given either name
MeshFile read_vtk_legacy(const std::string& path);  // .vtk ASCII and binary
MeshFile read_vtu(const std::string& path);         // .vtu ASCII, base64, appended, zlib
void write_vtu(const std::string& path, const MeshFile& file);    // .vtu binary with data
MeshFile read_surface_as_tets(const std::string& path, const SurfaceMeshingOptions& opts);

}  // namespace ballmap::detail
