// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/fit/multipatch_dofs.h"

#include <stdexcept>
#include <string>

#include "ballmap/core/union_find.h"

namespace ballmap {

MultipatchDofs number_dofs(const Multipatch& mp) {
  const int np = static_cast<int>(mp.patches.size());
  std::vector<int> offset(np + 1, 0);
  for (int p = 0; p < np; ++p) offset[p + 1] = offset[p] + static_cast<int>(mp.patches[p].control.rows());
  UnionFind uf(offset[np]);
  for (const Interface& f : mp.interfaces) {
    const TensorVolume &A = mp.patches[f.first.patch], &B = mp.patches[f.second.patch];
    const int na = side_direction(f.first.side), nb = side_direction(f.second.side);
    for (int d = 0; d < 3; ++d)
      if (d != na && A.count(d) != B.count(f.direction_map[d]))
        throw std::invalid_argument("multipatch numbering: interface of patches " + std::to_string(f.first.patch) + " and " +
                                    std::to_string(f.second.patch) + " has " + std::to_string(A.count(d)) + " and " +
                                    std::to_string(B.count(f.direction_map[d])) +
                                    " control points along matching directions (refined differently)");
    std::array<int, 3> ijk, q;
    ijk[na] = side_at_end(f.first.side) ? A.count(na) - 1 : 0;
    q[nb] = side_at_end(f.second.side) ? B.count(nb) - 1 : 0;
    const int t0 = na == 0 ? 1 : 0, t1 = na == 2 ? 1 : 2;
    for (ijk[t1] = 0; ijk[t1] < A.count(t1); ++ijk[t1])
      for (ijk[t0] = 0; ijk[t0] < A.count(t0); ++ijk[t0]) {
        for (int d : {t0, t1}) {
          const int e = f.direction_map[d];
          q[e] = f.same_orientation[d] ? ijk[d] : B.count(e) - 1 - ijk[d];
        }
        uf.unite(offset[f.first.patch] + A.index(ijk[0], ijk[1], ijk[2]), offset[f.second.patch] + B.index(q[0], q[1], q[2]));
      }
  }
  MultipatchDofs dofs;
  dofs.global.resize(np);
  std::vector<int> number(offset[np], -1);  // by union-find root
  for (int p = 0; p < np; ++p) {
    dofs.global[p].resize(offset[p + 1] - offset[p]);
    for (int i = 0; i < offset[p + 1] - offset[p]; ++i) {
      int& n = number[uf.find(offset[p] + i)];
      if (n < 0) n = dofs.count++;
      dofs.global[p][i] = n;
    }
  }
  dofs.on_boundary.assign(dofs.count, false);
  for (const PatchSide& s : mp.boundary) {
    const TensorVolume& V = mp.patches[s.patch];
    const int d = side_direction(s.side);
    const int na = V.count(d == 0 ? 1 : 0), nb = V.count(d == 2 ? 1 : 2);
    for (int b = 0; b < nb; ++b)
      for (int a = 0; a < na; ++a) dofs.on_boundary[dofs.global[s.patch][side_control_index(V, s.side, a, b)]] = true;
  }
  return dofs;
}

Eigen::Vector3d interface_partner_point(const Multipatch& mp, const Interface& f, const Eigen::Vector3d& uvw) {
  const TensorVolume &A = mp.patches[f.first.patch], &B = mp.patches[f.second.patch];
  Eigen::Vector3d q;
  for (int d = 0; d < 3; ++d) {
    const BSplineBasis &a = A.bases[d], &b = B.bases[f.direction_map[d]];
    const double t = (uvw(d) - a.lo()) / (a.hi() - a.lo());
    q(f.direction_map[d]) = b.lo() + (f.same_orientation[d] ? t : 1 - t) * (b.hi() - b.lo());
  }
  const int nb = side_direction(f.second.side);
  q(nb) = side_at_end(f.second.side) ? B.bases[nb].hi() : B.bases[nb].lo();
  return q;
}

}  // namespace ballmap
