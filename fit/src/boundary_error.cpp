// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/fit/boundary_error.h"

#include <cmath>
#include <stdexcept>
#include <vector>

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "ballmap/fit/bspline_basis.h"

namespace ballmap {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Triangle = Kernel::Triangle_3;
using Primitive = CGAL::AABB_triangle_primitive<Kernel, std::vector<Triangle>::const_iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;

// The parameter points of side s of patch V: the side's fixed parameter and a uniform grid of
// the two tangential directions.
std::vector<Eigen::Vector3d> side_samples(const TensorVolume& V, Side s, int samples_per_element) {
  const int normal = side_direction(s);
  std::array<std::vector<double>, 3> t;
  for (int d = 0; d < 3; ++d)
    t[d] = d == normal ? std::vector<double>{side_at_end(s) ? V.bases[d].hi() : V.bases[d].lo()}
                       : sample_parameters(V.bases[d], samples_per_element);
  std::vector<Eigen::Vector3d> uvw;
  for (double w : t[2])
    for (double v : t[1])
      for (double u : t[0]) uvw.emplace_back(u, v, w);
  return uvw;
}

}  // namespace

BoundaryError spline_boundary_error(const Multipatch& mp, const RowMatrixX3d& V, const RowMatrixX3i& F,
                                    int samples_per_element) {
  if (mp.boundary.empty()) throw std::invalid_argument("spline_boundary_error: the multipatch has no boundary side");
  if (F.rows() == 0) throw std::invalid_argument("spline_boundary_error: no surface triangles");
  if (samples_per_element < 1) throw std::invalid_argument("spline_boundary_error: samples_per_element must be >= 1");
  std::vector<Triangle> triangles;
  triangles.reserve(F.rows());
  auto point = [&](int v) { return Kernel::Point_3(V(v, 0), V(v, 1), V(v, 2)); };
  for (int f = 0; f < F.rows(); ++f) triangles.emplace_back(point(F(f, 0)), point(F(f, 1)), point(F(f, 2)));
  Tree tree(triangles.begin(), triangles.end());
  tree.accelerate_distance_queries();

  std::vector<Eigen::Vector3d> x, at;
  std::vector<const PatchSide*> side;
  for (const PatchSide& b : mp.boundary) {
    const TensorVolume& patch = mp.patches[b.patch];
    for (const Eigen::Vector3d& uvw : side_samples(patch, b.side, samples_per_element)) {
      x.push_back(patch.point(uvw));
      at.push_back(uvw);
      side.push_back(&b);
    }
  }
  std::vector<double> d2(x.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, x.size()), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i < r.end(); ++i) d2[i] = tree.squared_distance(Kernel::Point_3(x[i][0], x[i][1], x[i][2]));
  });
  BoundaryError e;
  e.samples = static_cast<long>(x.size());
  double sum = 0;
  for (size_t i = 0; i < d2.size(); ++i) {  // in sample order: the same bits with any thread count
    sum += d2[i];
    if (std::sqrt(d2[i]) > e.max || i == 0) {
      e.max = std::sqrt(d2[i]);
      e.max_side = *side[i], e.max_uvw = at[i], e.max_point = x[i];
    }
  }
  e.rms = std::sqrt(sum / static_cast<double>(d2.size()));
  e.diagonal = (V.colwise().maxCoeff() - V.colwise().minCoeff()).norm();
  e.max_rel = e.max / e.diagonal;
  e.rms_rel = e.rms / e.diagonal;
  return e;
}

}  // namespace ballmap
