// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/io/mesh_io.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>

#include "ballmap/core/error.h"
#include "formats.h"

namespace ballmap {

namespace {

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

// Looks at the first bytes to tell the format when the extension does not.
std::string sniff_extension(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open file for reading");
  std::string head(512, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<size_t>(in.gcount()));
  auto has = [&](const char* s) { return head.find(s) != std::string::npos; };
  if (has("MeshVersionFormatted")) return ".mesh";
  if (has("$MeshFormat")) return ".msh";
  if (has("# vtk DataFile")) return ".vtk";
  if (has("<VTKFile")) return ".vtu";
  if (head.rfind("OFF", 0) == 0) return ".off";
  if (head.rfind("ply", 0) == 0) return ".ply";
  if (head.rfind("solid", 0) == 0) return ".stl";
  return "";
}

constexpr const char* kSupported =
    "supported: .mesh .meshb .msh .node/.ele .vtk .vtu, surfaces .off .obj .stl .ply";

}  // namespace

bool is_surface_format(const std::string& path) {
  const std::string ext = lower_extension(path);
  return ext == ".off" || ext == ".obj" || ext == ".stl" || ext == ".ply";
}

MeshFile read_mesh(const std::string& path, const SurfaceMeshingOptions& surface) {
  if (std::filesystem::is_directory(path)) throw InputError(path, "is a directory, not a mesh file");
  std::string ext = lower_extension(path);
  const bool known = ext == ".mesh" || ext == ".meshb" || ext == ".msh" || ext == ".node" ||
                     ext == ".ele" || ext == ".vtk" || ext == ".vtu" || is_surface_format(path);
  if (!known) {
    if (ext == ".face") throw InputError(path, "a TetGen .face file holds no tets; give the .ele or .node file");
    std::string sniffed = sniff_extension(path);
    if (sniffed.empty())
      throw InputError(path, "unknown mesh format '" + ext + "' (" + kSupported + ")");
    ext = sniffed;
  }
  if (ext == ".mesh" || ext == ".meshb") return detail::read_medit(path);
  if (ext == ".msh") return detail::read_gmsh(path);
  if (ext == ".node" || ext == ".ele") return detail::read_tetgen(path);
  if (ext == ".vtk") return detail::read_vtk_legacy(path);
  if (ext == ".vtu") return detail::read_vtu(path);
  return detail::read_surface_as_tets(path, surface);
}

void write_mesh(const std::string& path, const MeshFile& file) {
  const std::string ext = lower_extension(path);
  if (ext == ".mesh") return detail::write_medit(path, file);
  if (ext == ".vtu") return detail::write_vtu(path, file);
  if (ext == ".msh") return detail::write_gmsh41(path, file);
  throw InputError(path, "cannot write format '" + ext + "' (writers: .mesh .vtu .msh)");
}

}  // namespace ballmap
