// SPDX-License-Identifier: GPL-3.0-or-later
// The small (_S) tet meshes of ../shared/data, read and checked, for the tests that run on real
// models; those tests skip where the folder is absent beside the clone.
#pragma once

#include <algorithm>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "ballmap/core/check.h"
#include "ballmap/io/mesh_io.h"

namespace ballmap {

// The folder of the shared tet meshes, BALLMAP_SHARED_DATA/tets (it may not exist).
inline std::filesystem::path shared_tets_dir() { return std::filesystem::path(BALLMAP_SHARED_DATA) / "tets"; }

// (file name, mesh) of every *_S.mesh of shared_tets_dir(), sorted by name, each passed through
// check_mesh. Precondition: the folder exists. Throws what read_mesh and check_mesh throw.
inline std::vector<std::pair<std::string, TetMesh>> shared_small_meshes() {
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(shared_tets_dir()))
    if (entry.path().filename().string().ends_with("_S.mesh")) files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  std::vector<std::pair<std::string, TetMesh>> meshes;
  for (const auto& path : files) {
    MeshFile file = read_mesh(path.string());
    check_mesh(file.mesh, path.string());
    meshes.emplace_back(path.filename().string(), std::move(file.mesh));
  }
  return meshes;
}

}  // namespace ballmap
