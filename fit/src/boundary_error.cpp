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

#include "ballmap/core/bspline_basis.h"

namespace ballmap {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Triangle = Kernel::Triangle_3;
using Primitive = CGAL::AABB_triangle_primitive<Kernel, std::vector<Triangle>::const_iterator>;
using AabbTree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;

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

void check_sampling(const Multipatch& mp, int samples_per_element) {
  if (mp.boundary.empty()) throw std::invalid_argument("spline_boundary_error: the multipatch has no boundary side");
  if (samples_per_element < 1) throw std::invalid_argument("spline_boundary_error: samples_per_element must be >= 1");
}

void check_arguments(const Multipatch& mp, const RowMatrixX3i& F, int samples_per_element) {
  check_sampling(mp, samples_per_element);
  if (F.rows() == 0) throw std::invalid_argument("spline_boundary_error: no surface triangles");
}

// The spline points of side_samples over every boundary side of mp, side by side, with their
// parameters and sides (optional).
std::vector<Eigen::Vector3d> boundary_points(const Multipatch& mp, int samples_per_element,
                                             std::vector<Eigen::Vector3d>* at = nullptr,
                                             std::vector<const PatchSide*>* side = nullptr) {
  std::vector<Eigen::Vector3d> x;
  for (const PatchSide& b : mp.boundary) {
    const TensorVolume& patch = mp.patches[b.patch];
    for (const Eigen::Vector3d& uvw : side_samples(patch, b.side, samples_per_element)) {
      x.push_back(patch.point(uvw));
      if (at) at->push_back(uvw);
      if (side) side->push_back(&b);
    }
  }
  return x;
}

}  // namespace

struct SurfaceProjector::Tree {
  std::vector<Triangle> triangles;
  AabbTree tree;
};

SurfaceProjector::SurfaceProjector(const RowMatrixX3d& V, const RowMatrixX3i& F) : tree_(std::make_unique<Tree>()) {
  if (F.rows() == 0) throw std::invalid_argument("surface projector: no surface triangles");
  tree_->triangles.reserve(F.rows());
  auto point = [&](int v) { return Kernel::Point_3(V(v, 0), V(v, 1), V(v, 2)); };
  for (int f = 0; f < F.rows(); ++f) tree_->triangles.emplace_back(point(F(f, 0)), point(F(f, 1)), point(F(f, 2)));
  tree_->tree.insert(tree_->triangles.begin(), tree_->triangles.end());
  tree_->tree.build();
  tree_->tree.accelerate_distance_queries();
}

SurfaceProjector::~SurfaceProjector() = default;

void SurfaceProjector::project(const std::vector<Eigen::Vector3d>& x, std::vector<Eigen::Vector3d>& closest,
                               std::vector<Eigen::Vector3d>& normal) const {
  closest.resize(x.size());
  normal.resize(x.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, x.size()), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i < r.end(); ++i) {
      const auto [c, t] = tree_->tree.closest_point_and_primitive(Kernel::Point_3(x[i][0], x[i][1], x[i][2]));
      closest[i] = Eigen::Vector3d(c.x(), c.y(), c.z());
      const Kernel::Vector_3 n = CGAL::cross_product(t->vertex(1) - t->vertex(0), t->vertex(2) - t->vertex(0));
      normal[i] = Eigen::Vector3d(n.x(), n.y(), n.z()).normalized();
    }
  });
}

std::vector<double> SurfaceProjector::squared_distances(const std::vector<Eigen::Vector3d>& x) const {
  std::vector<double> d2(x.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, x.size()), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i < r.end(); ++i)
      d2[i] = tree_->tree.squared_distance(Kernel::Point_3(x[i][0], x[i][1], x[i][2]));
  });
  return d2;
}

std::vector<BoundaryElementError> boundary_element_errors(const Multipatch& mp, const RowMatrixX3d& V,
                                                          const RowMatrixX3i& F, int samples_per_element) {
  check_arguments(mp, F, samples_per_element);
  const std::vector<double> d2 = SurfaceProjector(V, F).squared_distances(boundary_points(mp, samples_per_element));
  std::vector<BoundaryElementError> errors;
  size_t first = 0;  // the side's first sample
  const int m = samples_per_element;
  for (const PatchSide& b : mp.boundary) {
    const TensorVolume& patch = mp.patches[b.patch];
    const int normal = side_direction(b.side);
    const int d0 = normal == 0 ? 1 : 0, d1 = normal == 2 ? 1 : 2;  // side_samples' loop order: d0 fastest
    const std::vector<double> k0 = patch.bases[d0].breakpoints(), k1 = patch.bases[d1].breakpoints();
    const size_t n0 = (k0.size() - 1) * m + 1, n1 = (k1.size() - 1) * m + 1;
    for (size_t e1 = 0; e1 + 1 < k1.size(); ++e1)
      for (size_t e0 = 0; e0 + 1 < k0.size(); ++e0) {
        BoundaryElementError e{b, {d0, d1}, {k0[e0], k1[e1]}, {k0[e0 + 1], k1[e1 + 1]}, 0};
        for (size_t j = e1 * m; j <= (e1 + 1) * m; ++j)
          for (size_t i = e0 * m; i <= (e0 + 1) * m; ++i) e.max = std::max(e.max, std::sqrt(d2[first + j * n0 + i]));
        errors.push_back(e);
      }
    first += n0 * n1;
  }
  return errors;
}

BoundaryError spline_boundary_error(const Multipatch& mp, const RowMatrixX3d& V, const RowMatrixX3i& F,
                                    int samples_per_element) {
  check_arguments(mp, F, samples_per_element);
  return spline_boundary_error(mp, SurfaceProjector(V, F), (V.colwise().maxCoeff() - V.colwise().minCoeff()).norm(),
                               samples_per_element);
}

BoundaryError spline_boundary_error(const Multipatch& mp, const SurfaceProjector& surface, double diagonal,
                                    int samples_per_element) {
  check_sampling(mp, samples_per_element);
  std::vector<Eigen::Vector3d> at;
  std::vector<const PatchSide*> side;
  const std::vector<Eigen::Vector3d> x = boundary_points(mp, samples_per_element, &at, &side);
  const std::vector<double> d2 = surface.squared_distances(x);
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
  e.diagonal = diagonal;
  e.max_rel = e.max / e.diagonal;
  e.rms_rel = e.rms / e.diagonal;
  return e;
}

}  // namespace ballmap
