// SPDX-License-Identifier: GPL-3.0-or-later
// A triangulated unit sphere for the boundary tests: the six shells' outer sides of the exact
// cubed-sphere map sampled on an m by m grid each, two triangles per cell.
#pragma once

#include <vector>

#include "ballmap/core/tet_mesh.h"
#include "ballmap/fit/cubed_sphere.h"

namespace ballmap {

inline void sphere_surface(int m, RowMatrixX3d& V, RowMatrixX3i& F) {
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector3i> tris;
  for (int patch = 1; patch < kCubedSpherePatches; ++patch) {
    const int base = static_cast<int>(points.size());
    for (int j = 0; j <= m; ++j)
      for (int i = 0; i <= m; ++i) points.push_back(cubed_sphere_map(patch, Eigen::Vector3d(double(i) / m, double(j) / m, 1)));
    for (int j = 0; j < m; ++j)
      for (int i = 0; i < m; ++i) {
        const int a = base + j * (m + 1) + i;
        tris.emplace_back(a, a + 1, a + m + 2);
        tris.emplace_back(a, a + m + 2, a + m + 1);
      }
  }
  V.resize(points.size(), 3);
  for (size_t i = 0; i < points.size(); ++i) V.row(i) = points[i].transpose();
  F.resize(tris.size(), 3);
  for (size_t i = 0; i < tris.size(); ++i) F.row(i) = tris[i].transpose();
}

}  // namespace ballmap
