// SPDX-License-Identifier: GPL-3.0-or-later
// Reading and writing tet meshes in every supported format, chosen by extension
// (and by content where the extension is ambiguous). All writes are atomic.
#pragma once

#include <string>

#include "ballmap/io/mesh_file.h"

namespace ballmap {

// Options for turning a closed surface (.off .obj .stl .ply) into a tet mesh.
struct SurfaceMeshingOptions {
  double cell_size = 0;      // target tet circumradius bound, in input units; 0: automatic
  int target_vertices = 0;   // approximate number of mesh vertices wanted; 0: use cell_size
  double feature_angle = 60; // dihedral angle (degrees) above which edges are protected as sharp
};

// Reads a tet mesh. Formats: Medit .mesh/.meshb, Gmsh .msh (2.2, 4.1; ASCII and
// binary), TetGen .node/.ele, VTK legacy .vtk (ASCII, binary), VTK XML .vtu;
// closed surfaces .off .obj .stl .ply are tetrahedralized with CGAL Mesh_3.
// Throws InputError naming the file, the fault and the element on bad input.
MeshFile read_mesh(const std::string& path, const SurfaceMeshingOptions& surface = {});

// Writes .mesh (Medit ASCII), .vtu (binary, with data arrays) or .msh (Gmsh 4.1).
// Writes to a temporary name in the same folder and renames it when complete.
// Throws InputError for an unsupported extension, std::runtime_error on I/O failure.
void write_mesh(const std::string& path, const MeshFile& file);

// True when the extension names a closed-surface format (.off .obj .stl .ply).
bool is_surface_format(const std::string& path);

}  // namespace ballmap
