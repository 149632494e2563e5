// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/io/implicit_mesher.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Labeled_mesh_domain_3.h>
#include <CGAL/Mesh_complex_3_in_triangulation_3.h>
#include <CGAL/Mesh_criteria_3.h>
#include <CGAL/Mesh_triangulation_3.h>

#include "mesh_3_common.h"

namespace ballmap {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Domain = CGAL::Labeled_mesh_domain_3<K>;
// Sequential: the parallel mesher's result depends on thread scheduling.
using Tr = CGAL::Mesh_triangulation_3<Domain, CGAL::Default, CGAL::Sequential_tag>::type;
using C3t3 = CGAL::Mesh_complex_3_in_triangulation_3<Tr>;
using Criteria = CGAL::Mesh_criteria_3<Tr>;
namespace params = CGAL::parameters;

void require_positive(double value, const char* name) {
  if (!(value > 0)) throw std::invalid_argument(std::string("mesh_implicit: ") + name + " must be positive");
}

void validate(const ImplicitShape& shape, const ImplicitMeshingOptions& o) {
  if (!shape.f) throw std::invalid_argument("mesh_implicit: the shape has no function");
  require_positive(shape.bounding_radius, "bounding_radius");
  if (!o.size_field) require_positive(o.size, "size");
  if (!(o.facet_distance >= 0)) throw std::invalid_argument("mesh_implicit: facet_distance must not be negative");
  require_positive(o.facet_angle, "facet_angle");
  require_positive(o.radius_edge_ratio, "radius_edge_ratio");
}

// The domain {f < 0} inside the bounding sphere, enlarged by 5% since Mesh_3 needs the solid
// strictly inside it. The surface is located by bisection to 1e-6 of the sphere's size.
Domain make_domain(const ImplicitShape& shape) {
  const double r = 1.05 * shape.bounding_radius;
  const K::Point_3 c(shape.center.x(), shape.center.y(), shape.center.z());
  auto f = [&shape](const K::Point_3& p) { return shape.f(Eigen::Vector3d(p.x(), p.y(), p.z())); };
  return Domain::create_implicit_mesh_domain(f, K::Sphere_3(c, r * r), params::relative_error_bound = 1e-6);
}

// A Mesh_3 sizing field: `scale` times the options' size field at the point asked for.
struct ScaledSizeField {
  std::function<double(const Eigen::Vector3d&)> size;
  double scale;
  K::FT operator()(const K::Point_3& p, int, const Domain::Index&) const {
    const double s = size(Eigen::Vector3d(p.x(), p.y(), p.z()));
    if (!(s > 0) || !std::isfinite(s))
      throw std::invalid_argument("mesh_implicit: size_field is not positive at (" + std::to_string(p.x()) + ", " +
                                  std::to_string(p.y()) + ", " + std::to_string(p.z()) + ")");
    return scale * s;
  }
};

// Boundary triangles and tets both get the radius bound that makes `size` (or the size field) their
// mean edge length; the surface stays within facet_distance (default a tenth of the size) of the
// implicit surface.
Criteria make_criteria(const ImplicitMeshingOptions& o) {
  if (o.size_field) {
    const ScaledSizeField radius_bound{o.size_field, 1 / detail::kMeanEdgePerRadiusBound};
    const ScaledSizeField distance{o.size_field, 0.1};
    if (o.facet_distance > 0)
      return Criteria(params::facet_angle = o.facet_angle, params::facet_size = radius_bound,
                      params::facet_distance = o.facet_distance,
                      params::cell_radius_edge_ratio = o.radius_edge_ratio, params::cell_size = radius_bound);
    return Criteria(params::facet_angle = o.facet_angle, params::facet_size = radius_bound,
                    params::facet_distance = distance, params::cell_radius_edge_ratio = o.radius_edge_ratio,
                    params::cell_size = radius_bound);
  }
  const double radius_bound = o.size / detail::kMeanEdgePerRadiusBound;
  const double facet_distance = o.facet_distance > 0 ? o.facet_distance : o.size / 10;
  return Criteria(params::facet_angle = o.facet_angle, params::facet_size = radius_bound,
                  params::facet_distance = facet_distance,
                  params::cell_radius_edge_ratio = o.radius_edge_ratio, params::cell_size = radius_bound);
}

}  // namespace

TetMesh mesh_implicit(const ImplicitShape& shape, const ImplicitMeshingOptions& options) {
  validate(shape, options);
  const Domain domain = make_domain(shape);
  const C3t3 c3t3 = detail::make_reproducible_mesh<C3t3>(domain, make_criteria(options), options.optimize);
  if (c3t3.number_of_cells_in_complex() == 0)
    throw std::runtime_error("mesh_implicit: Mesh_3 produced no tets (is the solid empty, or thinner than size?)");
  return detail::c3t3_to_tet_mesh(c3t3);
}

}  // namespace ballmap
