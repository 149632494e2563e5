// SPDX-License-Identifier: GPL-3.0-or-later
#include "power_diagram.h"

#include <algorithm>
#include <utility>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Regular_triangulation_3.h>
#include <CGAL/Regular_triangulation_cell_base_3.h>
#include <CGAL/Regular_triangulation_vertex_base_3.h>
#include <CGAL/Spatial_sort_traits_adapter_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>
#include <CGAL/property_map.h>
#include <CGAL/spatial_sort.h>

namespace ballmap::detail {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
// Vertices carry their site index; cells drop the hidden points (we find them as the sites that
// are no vertex, which is all we need of them).
using VertexBase =
    CGAL::Triangulation_vertex_base_with_info_3<int, Kernel, CGAL::Regular_triangulation_vertex_base_3<Kernel>>;
using CellBase =
    CGAL::Regular_triangulation_cell_base_3<Kernel, CGAL::Triangulation_cell_base_3<Kernel>, CGAL::Discard_hidden_points>;
using Tds = CGAL::Triangulation_data_structure_3<VertexBase, CellBase>;
using RegularTriangulation = CGAL::Regular_triangulation_3<Kernel, Tds>;
using WeightedPoint = Kernel::Weighted_point_3;

// The sites in CGAL's spatial order (as its range constructor inserts them).
std::vector<std::size_t> spatial_order(const RowMatrixX3d& P) {
  std::vector<Kernel::Point_3> points;
  points.reserve(P.rows());
  for (int u = 0; u < P.rows(); ++u) points.emplace_back(P(u, 0), P(u, 1), P(u, 2));
  std::vector<std::size_t> order(P.rows());
  for (std::size_t u = 0; u < order.size(); ++u) order[u] = u;
  const auto position = CGAL::make_property_map(points);
  CGAL::spatial_sort(order.begin(), order.end(),
                     CGAL::Spatial_sort_traits_adapter_3<Kernel, decltype(position)>(position));
  return order;
}

// Inserts the sites in `order` into an empty rt. With stop_at_hidden, stops at the first hidden
// site (a site that is no vertex on insertion, or that a later site removes) and returns false.
bool insert_sites(RegularTriangulation& rt, const RowMatrixX3d& P, const Eigen::VectorXd& weights,
                  const std::vector<std::size_t>& order, bool stop_at_hidden) {
  RegularTriangulation::Cell_handle hint;
  std::size_t inserted = 0;
  for (std::size_t u : order) {
    const RegularTriangulation::Vertex_handle v =
        rt.insert(WeightedPoint(Kernel::Point_3(P(u, 0), P(u, 1), P(u, 2)), weights[u]), hint);
    ++inserted;
    if (v != RegularTriangulation::Vertex_handle()) {
      v->info() = static_cast<int>(u);
      hint = v->cell();
    }
    if (stop_at_hidden && rt.number_of_vertices() < inserted) return false;
  }
  return true;
}

// Gives the vertices their new weights and tells whether the triangulation is still regular: in
// dimension 3 with no hidden point, every interior facet strictly locally regular (the vertex
// opposite a cell across it outside the cell's power sphere), tested once per facet.
bool reweight_if_still_regular(RegularTriangulation& rt, const Eigen::VectorXd& weights) {
  if (rt.dimension() < 3 || rt.number_of_vertices() != static_cast<std::size_t>(weights.size())) return false;
  for (auto v = rt.finite_vertices_begin(); v != rt.finite_vertices_end(); ++v)
    v->set_point(WeightedPoint(v->point().point(), weights[v->info()]));
  for (auto c = rt.finite_cells_begin(); c != rt.finite_cells_end(); ++c)
    for (int i = 0; i < 4; ++i) {
      const RegularTriangulation::Cell_handle n = c->neighbor(i);
      if (rt.is_infinite(n) || &*n < &*c) continue;
      if (rt.side_of_power_sphere(c, n->vertex(n->index(c))->point()) != CGAL::ON_UNBOUNDED_SIDE) return false;
    }
  return true;
}

// In dimension 3 every finite edge is an edge of some finite cell, so the neighbours of u are the
// other vertices of u's finite cells: each cell lists its 3 other vertices into u's bucket, and a
// stamp per site keeps the first of each. One pass over the cells and no circulation around the
// vertices (3x faster than CGAL's finite_adjacent_vertices per vertex). Below dimension 3 (all
// sites coplanar or collinear) the finite edges are listed.
void read_adjacency(const RegularTriangulation& rt, int n, PowerAdjacency& adjacency) {
  adjacency.hidden.assign(n, 1);
  for (auto v = rt.finite_vertices_begin(); v != rt.finite_vertices_end(); ++v) adjacency.hidden[v->info()] = 0;
  adjacency.hidden_count = n - static_cast<int>(rt.number_of_vertices());
  // Calls pair(u, v) for ordered pairs of joined sites, each pair at least once.
  auto for_each_pair = [&rt](auto&& pair) {
    if (rt.dimension() == 3) {
      for (auto c = rt.finite_cells_begin(); c != rt.finite_cells_end(); ++c)
        for (int i = 0; i < 4; ++i)
          for (int j = 0; j < 4; ++j)
            if (j != i) pair(c->vertex(i)->info(), c->vertex(j)->info());
    } else {
      for (auto e = rt.finite_edges_begin(); e != rt.finite_edges_end(); ++e) {
        const int a = e->first->vertex(e->second)->info(), b = e->first->vertex(e->third)->info();
        pair(a, b);
        pair(b, a);
      }
    }
  };
  std::vector<int> bucket(n + 1, 0);
  for_each_pair([&](int u, int) { ++bucket[u + 1]; });
  for (int u = 0; u < n; ++u) bucket[u + 1] += bucket[u];
  std::vector<int> listed(bucket[n]), next(bucket.begin(), bucket.end() - 1);
  for_each_pair([&](int u, int v) { listed[next[u]++] = v; });
  std::vector<int> stamp(n, -1);
  adjacency.offset.assign(n + 1, 0);
  adjacency.neighbours.clear();
  adjacency.neighbours.reserve(listed.size() / 4);
  for (int u = 0; u < n; ++u) {
    const std::size_t first = adjacency.neighbours.size();
    for (int k = bucket[u]; k < bucket[u + 1]; ++k)
      if (stamp[listed[k]] != u) {
        stamp[listed[k]] = u;
        adjacency.neighbours.push_back(listed[k]);
      }
    std::sort(adjacency.neighbours.begin() + first, adjacency.neighbours.end());
    adjacency.offset[u + 1] = static_cast<int>(adjacency.neighbours.size());
  }
}

}  // namespace

struct PowerDiagram::Triangulation {
  RegularTriangulation rt;
};

PowerDiagram::PowerDiagram() = default;
PowerDiagram::PowerDiagram(PowerDiagram&&) noexcept = default;
PowerDiagram& PowerDiagram::operator=(PowerDiagram&&) noexcept = default;
PowerDiagram::~PowerDiagram() = default;

bool PowerDiagram::compute(const RowMatrixX3d& P, const Eigen::VectorXd& weights, bool stop_at_hidden) {
  reused_ = triangulation_ && reweight_if_still_regular(triangulation_->rt, weights);
  if (reused_) return true;
  if (order_.size() != static_cast<std::size_t>(P.rows()) || sorted_points_ != P) {
    order_ = spatial_order(P);
    sorted_points_ = P;
  }
  triangulation_ = std::make_unique<Triangulation>();
  if (!insert_sites(triangulation_->rt, P, weights, order_, stop_at_hidden)) {
    triangulation_.reset();
    return false;
  }
  read_adjacency(triangulation_->rt, static_cast<int>(P.rows()), adjacency_);
  return true;
}

}  // namespace ballmap::detail
