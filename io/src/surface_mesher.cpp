// SPDX-License-Identifier: GPL-3.0-or-later
// read_surface_as_tets: a closed triangle surface (.off .obj .stl .ply) read with OpenMesh, checked,
// oriented outward and tetrahedralized with CGAL Mesh_3, sharp edges protected.
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>
#include <unordered_map>
#include <utility>
#include <vector>

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Mesh_complex_3_in_triangulation_3.h>
#include <CGAL/Mesh_criteria_3.h>
#include <CGAL/Mesh_triangulation_3.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Polyhedral_mesh_domain_with_features_3.h>
#include <CGAL/Surface_mesh.h>

#include "ballmap/core/error.h"
#include "formats.h"
#include "mesh_3_common.h"

namespace ballmap::detail {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_3;
using SurfaceMesh = CGAL::Surface_mesh<Point>;
using Domain = CGAL::Polyhedral_mesh_domain_with_features_3<K, SurfaceMesh>;
// Sequential: the parallel mesher's result depends on thread scheduling.
using Tr = CGAL::Mesh_triangulation_3<Domain, CGAL::Default, CGAL::Sequential_tag>::type;
using C3t3 = CGAL::Mesh_complex_3_in_triangulation_3<Tr, Domain::Corner_index, Domain::Curve_index>;
using Criteria = CGAL::Mesh_criteria_3<Tr>;
namespace params = CGAL::parameters;

using Triangle = std::array<int, 3>;

// The surface as read: points in file order (0-based, as messages number them) and triangles.
// Triangles refer to the first point at each position, so coincident points act as one vertex.
struct Soup {
  std::vector<Point> points;
  std::vector<Triangle> triangles;
};

// ---------------------------------------------------------------------------------------------
// Reading

struct OpenMeshTraits : OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
};
using OpenMeshSurface = OpenMesh::TriMesh_ArrayKernelT<OpenMeshTraits>;

// Collects what OpenMesh's readers report on omerr (skipped faces, parse errors) instead of letting
// it reach stderr, so that the faults it names can go into the InputError. omerr is process-wide:
// surfaces are not to be read from several threads at once.
class OpenMeshErrorLog {
 public:
  OpenMeshErrorLog() : was_enabled_(omerr().is_enabled()), had_stderr_(omerr().disconnect(std::cerr)) {
    omerr().connect(text_);
    omerr().enable();
  }
  ~OpenMeshErrorLog() {
    omerr().flush();
    omerr().disconnect(text_);
    if (had_stderr_) omerr().connect(std::cerr);
    if (!was_enabled_) omerr().disable();
  }
  OpenMeshErrorLog(const OpenMeshErrorLog&) = delete;
  OpenMeshErrorLog& operator=(const OpenMeshErrorLog&) = delete;

  bool contains(const char* message) {
    omerr().flush();
    return text_.str().find(message) != std::string::npos;
  }
  std::string first_line() {
    omerr().flush();
    const std::string all = text_.str();
    return all.substr(0, all.find('\n'));
  }

 private:
  std::ostringstream text_;
  bool was_enabled_;
  bool had_stderr_;
};

// Reads with OpenMesh (polygons are split into triangles; the STL reader merges the copies of a
// vertex that STL stores per triangle). OpenMesh reads coordinates in single precision.
OpenMeshSurface read_with_openmesh(const std::string& path) {
  if (!std::ifstream(path)) throw InputError(path, "cannot open the file for reading");
  OpenMeshSurface mesh;
  OpenMeshErrorLog log;
  if (!OpenMesh::IO::read_mesh(mesh, path)) {
    const std::string reason = log.first_line();
    throw InputError(path, "cannot read the surface: " + (reason.empty() ? "not a valid file of its format" : reason));
  }
  if (log.contains("invalid vertex index")) throw InputError(path, "a face refers to a vertex that does not exist");
  if (log.contains("equal vertices")) throw InputError(path, "degenerate face: a face repeats a vertex");
  if (mesh.n_faces() == 0) throw InputError(path, "no faces: not a surface");
  return mesh;
}

// OpenMesh's halfedge structure cannot hold non-manifold or inconsistently oriented faces: its
// importer gives each such face its own copies of the vertices. Mapping every vertex to the first
// vertex at the same position undoes that, so the checks below see the surface as the file has it.
Soup to_soup(const OpenMeshSurface& mesh) {
  Soup soup;
  std::map<std::array<double, 3>, int> first_at;
  std::vector<int> canonical(mesh.n_vertices());
  for (const auto v : mesh.vertices()) {
    const auto& p = mesh.point(v);
    soup.points.emplace_back(p[0], p[1], p[2]);
    canonical[v.idx()] = first_at.try_emplace({p[0], p[1], p[2]}, v.idx()).first->second;
  }
  for (const auto f : mesh.faces()) {
    Triangle t;
    int i = 0;
    for (const auto v : mesh.fv_range(f)) t[i++] = canonical[v.idx()];
    soup.triangles.push_back(t);
  }
  return soup;
}

// ---------------------------------------------------------------------------------------------
// Checks: each throws an InputError naming the fault, how often it occurs and one instance.

std::string coordinates(const Point& p) {
  char text[96];
  std::snprintf(text, sizeof text, "(%.6g, %.6g, %.6g)", p.x(), p.y(), p.z());
  return text;
}

std::string count_of(int n, const std::string& noun) {
  return std::to_string(n) + " " + noun + (n == 1 ? "" : "s");
}

std::string edge_text(const Soup& soup, int a, int b) {
  return "the edge between vertices " + std::to_string(a) + " and " + std::to_string(b) +
         " (0-based) at " + coordinates(CGAL::midpoint(soup.points[a], soup.points[b]));
}

std::string triangle_text(const Triangle& t) {
  return "the triangle with vertices " + std::to_string(t[0]) + " " + std::to_string(t[1]) + " " +
         std::to_string(t[2]) + " (0-based)";
}

void check_degenerate(const std::string& path, const Soup& soup) {
  int count = 0;
  const Triangle* example = nullptr;
  for (const Triangle& t : soup.triangles) {
    if (CGAL::collinear(soup.points[t[0]], soup.points[t[1]], soup.points[t[2]])) {  // exact predicate
      if (count++ == 0) example = &t;
    }
  }
  if (count > 0)
    throw InputError(path, "degenerate: " + count_of(count, "zero-area triangle") + ", e.g. " + triangle_text(*example));
}

std::uint64_t edge_key(int a, int b) {
  return (static_cast<std::uint64_t>(std::min(a, b)) << 32) | static_cast<std::uint32_t>(std::max(a, b));
}

struct EdgeUse {
  int triangles = 0;  // how many triangles have this edge
  int forward = 0;    // how many of them traverse it from the smaller vertex index to the larger
};

std::unordered_map<std::uint64_t, EdgeUse> count_edge_uses(const Soup& soup) {
  std::unordered_map<std::uint64_t, EdgeUse> uses;
  for (const Triangle& t : soup.triangles) {
    for (int i = 0; i < 3; ++i) {
      const int a = t[i], b = t[(i + 1) % 3];
      EdgeUse& use = uses[edge_key(a, b)];
      ++use.triangles;
      if (a < b) ++use.forward;
    }
  }
  return uses;
}

// Throws "FAULT: N NOUNs DESCRIPTION, e.g. the edge ..." if some edge's use is a fault, naming the
// first such edge in file order.
template <typename Predicate>
void check_edges(const std::string& path, const Soup& soup, const std::unordered_map<std::uint64_t, EdgeUse>& uses,
                 Predicate is_fault, const std::string& fault, const std::string& noun, const std::string& description) {
  int count = 0;
  for (const auto& [key, use] : uses) count += is_fault(use);
  if (count == 0) return;
  for (const Triangle& t : soup.triangles) {
    for (int i = 0; i < 3; ++i) {
      const int a = t[i], b = t[(i + 1) % 3];
      if (is_fault(uses.at(edge_key(a, b))))
        throw InputError(path, fault + ": " + count_of(count, noun) + " " + description + ", e.g. " +
                                   edge_text(soup, a, b));
    }
  }
}

void check_edges_manifold_and_oriented(const std::string& path, const Soup& soup) {
  const auto uses = count_edge_uses(soup);
  check_edges(path, soup, uses, [](const EdgeUse& u) { return u.triangles == 1; }, "not closed", "boundary edge",
              "(used by one triangle only)");
  check_edges(path, soup, uses, [](const EdgeUse& u) { return u.triangles > 2; }, "non-manifold", "edge",
              "shared by more than two triangles");
  check_edges(path, soup, uses, [](const EdgeUse& u) { return u.forward != 1; }, "inconsistent orientation", "edge",
              "along which both triangles run the same way");
}

// With every edge shared by two consistently oriented triangles, the triangles around a vertex v are
// linked in cycles: from a triangle (v, next, previous), step to the one across edge (previous, v),
// the one holding the halfedge (v, previous). A manifold vertex has a single cycle (a disk); two
// sheets touching at a point give two.
void check_vertices_manifold(const std::string& path, const Soup& soup) {
  std::unordered_map<std::uint64_t, int> triangle_of_halfedge;  // directed (a, b) → triangle
  for (int f = 0; f < static_cast<int>(soup.triangles.size()); ++f) {
    const Triangle& t = soup.triangles[f];
    for (int i = 0; i < 3; ++i)
      triangle_of_halfedge[(static_cast<std::uint64_t>(t[i]) << 32) | static_cast<std::uint32_t>(t[(i + 1) % 3])] = f;
  }
  std::vector<int> corners(soup.points.size(), 0);
  for (const Triangle& t : soup.triangles)
    for (int v : t) ++corners[v];
  std::vector<char> visited(soup.points.size(), 0);
  for (int f = 0; f < static_cast<int>(soup.triangles.size()); ++f) {
    for (int v : soup.triangles[f]) {
      if (visited[v]) continue;
      visited[v] = 1;
      int cycle = 0, g = f;
      do {
        const Triangle& t = soup.triangles[g];
        const int i = t[0] == v ? 0 : t[1] == v ? 1 : 2;
        const int previous = t[(i + 2) % 3];
        g = triangle_of_halfedge.at((static_cast<std::uint64_t>(v) << 32) | static_cast<std::uint32_t>(previous));
        ++cycle;
      } while (g != f);
      if (cycle != corners[v])
        throw InputError(path, "non-manifold vertex " + std::to_string(v) + " (0-based) at " +
                                   coordinates(soup.points[v]) + ": its triangles form separate fans (one holds " +
                                   std::to_string(cycle) + " of its " + std::to_string(corners[v]) +
                                   "), the surface touches itself there");
    }
  }
}

int find_root(std::vector<int>& parent, int i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

void check_one_component(const std::string& path, const Soup& soup) {
  std::vector<int> parent(soup.points.size());
  std::iota(parent.begin(), parent.end(), 0);
  for (const Triangle& t : soup.triangles)
    for (int i = 1; i < 3; ++i) parent[find_root(parent, t[i])] = find_root(parent, t[0]);
  std::map<int, int> triangles_per_component;
  for (const Triangle& t : soup.triangles) ++triangles_per_component[find_root(parent, t[0])];
  if (triangles_per_component.size() == 1) return;
  std::string sizes;
  for (const auto& [root, n] : triangles_per_component) sizes += (sizes.empty() ? "" : ", ") + std::to_string(n);
  throw InputError(path, "more than one component: the surface has " + std::to_string(triangles_per_component.size()) +
                             " connected components (" + sizes + " triangles); one closed surface is needed");
}

// The volume enclosed, by the divergence theorem: positive when the triangles face outward.
double signed_volume(const Soup& soup) {
  double six_volume = 0;
  for (const Triangle& t : soup.triangles)
    six_volume += CGAL::determinant(soup.points[t[0]] - CGAL::ORIGIN, soup.points[t[1]] - CGAL::ORIGIN,
                                    soup.points[t[2]] - CGAL::ORIGIN);
  return six_volume / 6;
}

// The soup's triangles as a Surface_mesh: triangle i becomes face i; unused points are left out.
SurfaceMesh to_surface_mesh(const Soup& soup) {
  SurfaceMesh mesh;
  std::vector<SurfaceMesh::Vertex_index> vertex(soup.points.size());
  std::vector<char> used(soup.points.size(), 0);
  for (const Triangle& t : soup.triangles)
    for (int v : t) used[v] = 1;
  for (size_t i = 0; i < soup.points.size(); ++i)
    if (used[i]) vertex[i] = mesh.add_vertex(soup.points[i]);
  for (const Triangle& t : soup.triangles) mesh.add_face(vertex[t[0]], vertex[t[1]], vertex[t[2]]);
  return mesh;
}

void check_no_self_intersections(const std::string& path, const Soup& soup, const SurfaceMesh& mesh) {
  std::vector<std::pair<SurfaceMesh::Face_index, SurfaceMesh::Face_index>> pairs;
  CGAL::Polygon_mesh_processing::self_intersections(mesh, std::back_inserter(pairs));
  if (pairs.empty()) return;
  auto ordered = [](const auto& p) {
    const int f = static_cast<int>(p.first), g = static_cast<int>(p.second);
    return std::pair<int, int>(std::min(f, g), std::max(f, g));
  };
  std::pair<int, int> first = ordered(pairs.front());
  for (const auto& p : pairs) first = std::min(first, ordered(p));
  throw InputError(path, "self-intersecting surface: " + count_of(static_cast<int>(pairs.size()), "pair") +
                             " of triangles intersect, e.g. " + triangle_text(soup.triangles[first.first]) +
                             " and " + triangle_text(soup.triangles[first.second]));
}

// ---------------------------------------------------------------------------------------------
// Meshing

// Without a cell size or target, aim at this many vertices: about 20k tets, the size of the
// paper's models and fast enough for every later stage.
constexpr int kAutomaticVertices = 4000;
// A Mesh_3 mesh holds about R³ of volume per vertex, R its cell and facet radius bound, so n
// vertices in volume V need R = (V / n)^(1/3). Measured, 0.8–1.2·R³ per vertex at 4000 vertices
// wanted (the unit ball and two scanned models): the
// larger the share of boundary vertices (which have half a ball of tets) and the more the surface
// needs refining to follow the input, the less volume per vertex. In terms of the mean edge
// a = 1.3·R (see kMeanEdgePerRadiusBound): a ≈ (2.2·V / n)^(1/3), while six regular tets (the
// average per interior vertex) of edge a fill 0.71·a³, i.e. a = (1.4·V / n)^(1/3) for a mesh
// without boundary.
constexpr double kVolumePerVertex = 1.0;

struct Sizing {
  double radius_bound;  // Mesh_3 cell_size and facet_size
  std::string origin;   // for the note
};

Sizing choose_sizing(const SurfaceMeshingOptions& opts, double volume) {
  if (opts.cell_size > 0) return {opts.cell_size, "given"};
  const int n = opts.target_vertices > 0 ? opts.target_vertices : kAutomaticVertices;
  const std::string origin = (opts.target_vertices > 0 ? "for " : "automatic, for ") + std::to_string(n) + " vertices";
  return {std::cbrt(volume / (kVolumePerVertex * n)), origin};
}

void validate(const SurfaceMeshingOptions& opts) {
  if (!(opts.cell_size >= 0)) throw std::invalid_argument("surface meshing: cell_size must not be negative");
  if (opts.target_vertices < 0) throw std::invalid_argument("surface meshing: target_vertices must not be negative");
  if (!(opts.feature_angle > 0 && opts.feature_angle <= 180))
    throw std::invalid_argument("surface meshing: feature_angle must be in (0, 180] degrees");
}

// Radius bound R for boundary triangles and tets, feature edges at most R long (so that the
// protecting balls along sharp edges are no coarser than the surface), surface within R/10 of the
// input, facet angles ≥ 25° and radius-edge ratio ≤ 3 (Mesh_3's usual bounds; its refinement is
// guaranteed to terminate for facet angles up to 30° and ratios down to 2).
Criteria make_criteria(double r) {
  return Criteria(params::edge_size = r, params::facet_angle = 25, params::facet_size = r,
                  params::facet_distance = r / 10, params::cell_radius_edge_ratio = 3, params::cell_size = r);
}

std::string format_number(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%.4g", x);
  return text;
}

// "N sharp feature curves and M corners", as the domain detected them.
std::string features_text(const Domain& domain) {
  std::vector<std::pair<Domain::Corner_index, Point>> corners;
  domain.get_corners(std::back_inserter(corners));
  std::vector<std::tuple<Domain::Curve_index, std::pair<Point, Domain::Index>, std::pair<Point, Domain::Index>>> curves;
  domain.get_curves(std::back_inserter(curves));
  return std::to_string(curves.size()) + " sharp feature curves and " + std::to_string(corners.size()) + " corners";
}

}  // namespace

MeshFile read_surface_as_tets(const std::string& path, const SurfaceMeshingOptions& opts) {
  validate(opts);
  Soup soup = to_soup(read_with_openmesh(path));
  check_degenerate(path, soup);
  check_edges_manifold_and_oriented(path, soup);
  check_vertices_manifold(path, soup);
  check_one_component(path, soup);

  MeshFile file;
  double volume = signed_volume(soup);
  if (volume < 0) {
    for (Triangle& t : soup.triangles) std::swap(t[1], t[2]);
    volume = -volume;
    file.notes.push_back("the surface faced inward: flipped it to face outward");
  }
  const SurfaceMesh surface = to_surface_mesh(soup);
  check_no_self_intersections(path, soup, surface);

  Domain domain(surface);
  domain.detect_features(opts.feature_angle);

  const Sizing sizing = choose_sizing(opts, volume);
  const C3t3 c3t3 = make_reproducible_mesh<C3t3>(domain, make_criteria(sizing.radius_bound), true);
  if (c3t3.number_of_cells_in_complex() == 0)
    throw InputError(path, "Mesh_3 produced no tets at cell size " + format_number(sizing.radius_bound) +
                               " (too large for this surface?)");
  file.mesh = c3t3_to_tet_mesh(c3t3);
  file.notes.push_back("meshed surface: " + std::to_string(soup.triangles.size()) + " triangles, " +
                       features_text(domain) + " protected (feature angle " + format_number(opts.feature_angle) + "°) → " +
                       std::to_string(file.mesh.num_vertices()) + " vertices, " +
                       std::to_string(file.mesh.num_tets()) + " tets (cell size " +
                       format_number(sizing.radius_bound) + ", " + sizing.origin + ")");
  return file;
}

}  // namespace ballmap::detail
