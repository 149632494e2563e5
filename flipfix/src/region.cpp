// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/flipfix/region.h"

#include <algorithm>
#include <iterator>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include "ballmap/core/union_find.h"

namespace ballmap {

namespace {

void sort_unique(std::vector<int>& v) {
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
}

// The elements (tets or triangles) incident to any of the vertices, sorted, unique.
std::vector<int> incident_elements(const VertexTets& incidence, const std::vector<int>& vertices) {
  std::vector<int> elements;
  for (int v : vertices)
    elements.insert(elements.end(), incidence.tet.begin() + incidence.offset[v],
                    incidence.tet.begin() + incidence.offset[v + 1]);
  sort_unique(elements);
  return elements;
}

// Local index of mesh vertex v: its rank in region.free, else num_free + its rank in region.fixed.
int local_index(const RingRegion& region, int v) {
  const auto f = std::lower_bound(region.free.begin(), region.free.end(), v);
  if (f != region.free.end() && *f == v) return static_cast<int>(f - region.free.begin());
  const auto x = std::lower_bound(region.fixed.begin(), region.fixed.end(), v);
  return static_cast<int>(region.free.size() + (x - region.fixed.begin()));
}

// G such that J = [x0 x1 x2 x3] G maps the reference tet (scaled source tet) to the image:
// G = [-1 -1 -1; I] R⁻¹ with R = scale [p1-p0, p2-p0, p3-p0].
Eigen::Matrix<double, 4, 3> jacobian_operator(const TetMesh& source, int t, double scale) {
  Eigen::Matrix3d R;
  for (int i = 0; i < 3; ++i) R.col(i) = scale * (source.V.row(source.T(t, i + 1)) - source.V.row(source.T(t, 0))).transpose();
  Eigen::Matrix<double, 4, 3> E;
  E << -1, -1, -1, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  return E * R.inverse();
}

}  // namespace

RingRegion ring_region(const VertexGraph& graph, const std::vector<int>& seeds, int rings) {
  RingRegion region;
  std::vector<char> seen(graph.offset.size() - 1, 0);
  std::vector<int> level = seeds;
  for (int v : level) seen[v] = 1;
  for (int d = 0; !level.empty(); ++d) {
    std::vector<int>& out = d <= rings ? region.free : region.fixed;
    out.insert(out.end(), level.begin(), level.end());
    if (d == rings + 1) break;
    std::vector<int> next;
    for (int v : level)
      for (int k = graph.offset[v]; k < graph.offset[v + 1]; ++k)
        if (!seen[graph.neighbor[k]]) {
          seen[graph.neighbor[k]] = 1;
          next.push_back(graph.neighbor[k]);
        }
    level = std::move(next);
  }
  std::sort(region.free.begin(), region.free.end());
  std::sort(region.fixed.begin(), region.fixed.end());
  return region;
}

std::vector<SeededRegion> merged_regions(const VertexGraph& graph, const std::vector<std::vector<int>>& clusters,
                                         int rings, int num_vertices) {
  const int n = static_cast<int>(clusters.size());
  std::vector<RingRegion> regions;
  regions.reserve(n);
  for (const auto& seeds : clusters) regions.push_back(ring_region(graph, seeds, rings));
  UnionFind sets(n);
  std::vector<int> owner(num_vertices, -1);  // the cluster of each seed vertex
  for (int c = 0; c < n; ++c)
    for (int v : clusters[c]) owner[v] = c;
  for (int c = 0; c < n; ++c)
    for (int v : regions[c].free)
      if (owner[v] >= 0) sets.unite(owner[v], c);
  // Groups in the order of their first cluster, hence of their smallest vertex.
  std::vector<int> group_of_root(n, -1), group(n);
  std::vector<std::vector<int>> members;
  for (int c = 0; c < n; ++c) {
    int& g = group_of_root[sets.find(c)];
    if (g < 0) {
      g = static_cast<int>(members.size());
      members.emplace_back();
    }
    members[g].push_back(c);
  }
  std::vector<SeededRegion> out;
  out.reserve(members.size());
  for (const auto& m : members) {
    if (m.size() == 1) {
      out.push_back({clusters[m[0]], std::move(regions[m[0]])});
      continue;
    }
    // The region of a union of seeds is the union of their regions.
    SeededRegion merged;
    for (int c : m) {
      merged.seeds.insert(merged.seeds.end(), clusters[c].begin(), clusters[c].end());
      merged.region.free.insert(merged.region.free.end(), regions[c].free.begin(), regions[c].free.end());
      merged.region.fixed.insert(merged.region.fixed.end(), regions[c].fixed.begin(), regions[c].fixed.end());
    }
    sort_unique(merged.seeds);
    sort_unique(merged.region.free);
    sort_unique(merged.region.fixed);
    std::vector<int> fixed;
    std::set_difference(merged.region.fixed.begin(), merged.region.fixed.end(), merged.region.free.begin(),
                        merged.region.free.end(), std::back_inserter(fixed));
    merged.region.fixed = std::move(fixed);
    out.push_back(std::move(merged));
  }
  return out;
}

RegionGeometry region_geometry(const TetMesh& source, double reference_scale, const Eigen::VectorXd& target_volume,
                               const Eigen::VectorXd& det_floor, const RowMatrixX3d& ball, const std::vector<char>& on_sphere, const RingRegion& region,
                               const VertexTets& incidence, const RowMatrixX3i& F, const VertexTets& face_incidence) {
  RegionGeometry g;
  g.num_free = static_cast<int>(region.free.size());
  g.vertex = region.free;
  g.vertex.insert(g.vertex.end(), region.fixed.begin(), region.fixed.end());
  for (int v : region.free) g.on_sphere.push_back(on_sphere[v]);
  g.fixed.resize(static_cast<int>(region.fixed.size()), 3);
  for (int k = 0; k < g.fixed.rows(); ++k) g.fixed.row(k) = ball.row(region.fixed[k]);

  g.tet_index = incident_elements(incidence, region.free);
  double total_target = 0;
  for (int t : g.tet_index) {
    std::array<int, 4> local;
    for (int i = 0; i < 4; ++i) local[i] = local_index(region, source.T(t, i));
    g.tets.push_back(local);
    g.jacobian_operator.push_back(jacobian_operator(source, t, reference_scale));
    g.target_volume.push_back(target_volume[t]);
    g.det_floor.push_back(det_floor[t]);
    total_target += target_volume[t];
  }

  double total_det = 0;
  g.face_index = incident_elements(face_incidence, region.free);
  for (int f : g.face_index) {
    std::array<int, 3> local;
    for (int i = 0; i < 3; ++i) local[i] = local_index(region, F(f, i));
    g.faces.push_back(local);
    Eigen::Matrix3d abc;
    for (int i = 0; i < 3; ++i) abc.col(i) = ball.row(F(f, i)).transpose();
    total_det += std::abs(abc.determinant());
  }
  if (!g.faces.empty() && total_det > 0) g.face_det_scale = total_det / static_cast<double>(g.faces.size());
  if (!g.tets.empty()) g.face_weight = total_target / static_cast<double>(g.tets.size());
  return g;
}

}  // namespace ballmap
