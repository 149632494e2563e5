// SPDX-License-Identifier: GPL-3.0-or-later
// What the two CGAL Mesh_3 translation units (surface_mesher.cpp, implicit_mesher.cpp) share: a
// reproducible make_mesh_3 run with the project's optimization settings, and the complex → TetMesh.
#pragma once

#include <unordered_map>
#include <vector>

#include <CGAL/Random.h>
#include <CGAL/make_mesh_3.h>

#include "ballmap/core/tet_mesh.h"

namespace ballmap::detail {

// Mesh_3 bounds radii, not edges: facet_size bounds a boundary triangle's circumradius (a/√3 for an
// equilateral triangle of edge a) and cell_size a tet's circumradius (a·√6/4 for a regular tet), so
// elements right at the bounds would have edges of 1.6–1.7 times them. Refinement stops once every
// element is below its bound, and the mean edge comes out at 1.31–1.32 times the bound (measured on
// the example shapes with facet_size = cell_size, at edge lengths 0.05–0.15 on solids of size ~2).
constexpr double kMeanEdgePerRadiusBound = 1.3;

// Runs make_mesh_3 reproducibly, optionally with the optimization passes:
//  - 10 ODT smoothing sweeps (more change little);
//  - sliver perturbation until every dihedral angle is above 20° (measured on the example shapes:
//    min angle ≥ 20° for ~10% more time than a 12° bound, while 24° costs up to 50% more);
//  - exudation with no bound (it only ever raises the smallest angle).
// Every time limit is 0 (none): make_mesh_3's defaults scale with the measured refinement time and
// would make the result depend on the machine's speed. Mesh_3 also draws from
// CGAL::get_default_random(), which CGAL 5.5 seeds from the clock: it is reseeded before each run.
template <typename C3t3, typename Domain, typename Criteria>
C3t3 make_reproducible_mesh(const Domain& domain, const Criteria& criteria, bool optimize) {
  namespace params = CGAL::parameters;
  CGAL::get_default_random() = CGAL::Random(0);
  if (!optimize) return CGAL::make_mesh_3<C3t3>(domain, criteria, params::no_perturb(), params::no_exude());
  return CGAL::make_mesh_3<C3t3>(
      domain, criteria, params::odt(params::time_limit = 0, params::max_iteration_number = 10),
      params::perturb(params::time_limit = 0, params::sliver_bound = 20),
      params::exude(params::time_limit = 0, params::sliver_bound = 0));
}

// The cells of the complex (the tets inside the domain) as a TetMesh. Vertices are numbered in
// order of first use, so triangulation vertices used by no cell of the complex are dropped.
// Triangulation_3 stores each cell with orientation(p0, p1, p2, p3) == POSITIVE, that is
// det[p1-p0, p2-p0, p3-p0] > 0 exactly: the TetMesh order.
template <typename C3t3>
TetMesh c3t3_to_tet_mesh(const C3t3& c3t3) {
  using Vertex_handle = typename C3t3::Triangulation::Vertex_handle;
  std::unordered_map<Vertex_handle, int> index;
  std::vector<Vertex_handle> used;
  TetMesh mesh;
  mesh.T.resize(static_cast<Eigen::Index>(c3t3.number_of_cells_in_complex()), 4);
  Eigen::Index row = 0;
  for (auto c = c3t3.cells_in_complex_begin(); c != c3t3.cells_in_complex_end(); ++c, ++row) {
    for (int i = 0; i < 4; ++i) {
      auto [it, inserted] = index.try_emplace(c->vertex(i), static_cast<int>(used.size()));
      if (inserted) used.push_back(c->vertex(i));
      mesh.T(row, i) = it->second;
    }
  }
  mesh.V.resize(static_cast<Eigen::Index>(used.size()), 3);
  for (size_t i = 0; i < used.size(); ++i) {
    const auto& p = c3t3.triangulation().point(used[i]);  // a weighted point
    mesh.V.row(static_cast<Eigen::Index>(i)) << CGAL::to_double(p.x()), CGAL::to_double(p.y()),
        CGAL::to_double(p.z());
  }
  return mesh;
}

}  // namespace ballmap::detail
