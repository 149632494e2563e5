// SPDX-License-Identifier: GPL-3.0-or-later
// Small synthetic tet meshes for the tests: Kuhn-subdivided cube grids with cells
// optionally removed (to make cavities and tori), all positively oriented.
#pragma once

#include <algorithm>
#include <array>
#include <functional>
#include <vector>

#include "ballmap/core/geometry.h"
#include "ballmap/core/tet_mesh.h"

namespace ballmap::testing {

// nx by ny by nz unit cubes on [0,nx]x[0,ny]x[0,nz], each split into the 6 Kuhn tets
// along the diagonal (0,0,0)-(1,1,1); keep(i,j,k) decides which cubes are present.
// Vertices of removed cubes that no tet uses are not emitted.
inline TetMesh cube_grid(int nx, int ny, int nz,
                         const std::function<bool(int, int, int)>& keep = [](int, int, int) { return true; }) {
  auto id = [&](int i, int j, int k) { return (k * (ny + 1) + j) * (nx + 1) + i; };
  std::vector<std::array<int, 4>> tets;
  const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        if (!keep(i, j, k)) continue;
        for (const auto& p : perms) {
          int c[3] = {i, j, k};
          std::array<int, 4> t;
          t[0] = id(c[0], c[1], c[2]);
          for (int s = 0; s < 3; ++s) {
            ++c[p[s]];
            t[s + 1] = id(c[0], c[1], c[2]);
          }
          tets.push_back(t);
        }
      }
  const int nv = (nx + 1) * (ny + 1) * (nz + 1);
  std::vector<int> remap(nv, -1);
  for (auto& t : tets)
    for (int& v : t) remap[v] = 0;
  TetMesh mesh;
  int n = 0;
  for (int& r : remap)
    if (r == 0) r = n++;
  mesh.V.resize(n, 3);
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i)
        if (remap[id(i, j, k)] >= 0) mesh.V.row(remap[id(i, j, k)]) << i, j, k;
  mesh.T.resize(static_cast<int>(tets.size()), 4);
  for (int t = 0; t < mesh.T.rows(); ++t) {
    for (int s = 0; s < 4; ++s) mesh.T(t, s) = remap[tets[t][s]];
    const Eigen::Vector3d a = mesh.V.row(mesh.T(t, 0)), b = mesh.V.row(mesh.T(t, 1)), c = mesh.V.row(mesh.T(t, 2)),
                          d = mesh.V.row(mesh.T(t, 3));
    if (signed_volume(a, b, c, d) < 0) std::swap(mesh.T(t, 1), mesh.T(t, 2));
  }
  return mesh;
}

// A single positively oriented tet: the corner of the unit cube.
inline TetMesh corner_tet() {
  TetMesh m;
  m.V.resize(4, 3);
  m.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  m.T.resize(1, 4);
  m.T << 0, 1, 2, 3;
  return m;
}

}  // namespace ballmap::testing
