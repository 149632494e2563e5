// SPDX-License-Identifier: GPL-3.0-or-later
// MeshFile: what a reader returns and a writer takes: the tet mesh, named
// point/cell data arrays, the index base of the format and the reader's notes.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "ballmap/core/tet_mesh.h"

namespace ballmap {

// A named data array: one row per point (or per tet), one column per component.
struct DataArray {
  std::string name;
  Eigen::MatrixXd values;  // #points (or #tets) by #components
};

struct MeshFile {
  TetMesh mesh;
  std::vector<DataArray> point_data;  // rows match mesh.V
  std::vector<DataArray> cell_data;   // rows match mesh.T
  int index_base = 0;                 // 1 where the format numbers elements from 1 (messages use it)
  std::vector<std::string> notes;     // e.g. "dropped 120 triangles and 4 hexahedra (kept 900 tets)"
};

}  // namespace ballmap
