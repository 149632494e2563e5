// SPDX-License-Identifier: GPL-3.0-or-later
// Spherical harmonic map (Alg. 1 and the conformal default): images on S², mass centre, folds,
// energy, agreement of the two methods, determinism, and 0 folds on the shared models.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>

#include <Eigen/Dense>

#include "ballmap/core/boundary.h"
#include "ballmap/core/normalize.h"
#include "ballmap/examples/shapes.h"
#include "ballmap/param/sphere_map.h"

#include "test_shared_models.h"

using namespace ballmap;
using Eigen::Vector3d;

namespace {

// The boundary surface of a normalized mesh.
SurfaceMesh boundary_of(const TetMesh& input) {
  const TetMesh mesh = normalized(input);
  return boundary_surface(mesh, boundary_faces(mesh.T)).surface;
}

// The boundary of an example shape, meshed once per test program.
const SurfaceMesh& example_surface(const std::string& name) {
  static std::map<std::string, SurfaceMesh> cache;
  auto it = cache.find(name);
  if (it == cache.end()) it = cache.emplace(name, boundary_of(make_example(name))).first;
  return it->second;
}

SphereMapResult map_with(const SurfaceMesh& surface, SphereMethod method) {
  SphereMapOptions options;
  options.method = method;
  return sphere_map(surface, options);
}

// A vertex position as an Eigen vector.
Vector3d point(const SurfaceMesh& s, SurfaceMesh::VertexHandle v) {
  const auto p = s.point(v);
  return {p[0], p[1], p[2]};
}

RowMatrixX3d positions(const SurfaceMesh& surface) {
  RowMatrixX3d V(static_cast<int>(surface.n_vertices()), 3);
  for (const auto v : surface.vertices()) V.row(v.idx()) = point(surface, v).transpose();
  return V;
}

// Cotangent weight of eq. 4 of the edge of halfedge h, from OpenMesh's halfedge structure (an
// implementation independent of the library's).
double cotangent_weight(const SurfaceMesh& s, SurfaceMesh::HalfedgeHandle h) {
  double k = 0;
  for (const auto g : {h, s.opposite_halfedge_handle(h)}) {
    const Vector3d w = point(s, s.to_vertex_handle(s.next_halfedge_handle(g)));
    const Vector3d a = point(s, s.from_vertex_handle(g)) - w, b = point(s, s.to_vertex_handle(g)) - w;
    k += a.dot(b) / a.cross(b).norm();
  }
  return k;
}

// Eq. 2: ½ Σ_{u,v} k_uv |f(u) - f(v)|² over the edges.
double energy_by_edges(const SurfaceMesh& s, const RowMatrixX3d& X) {
  double energy = 0;
  for (const auto e : s.edges()) {
    const auto h = s.halfedge_handle(e, 0);
    const int u = s.from_vertex_handle(h).idx(), v = s.to_vertex_handle(h).idx();
    energy += 0.5 * cotangent_weight(s, h) * (X.row(u) - X.row(v)).squaredNorm();
  }
  return energy;
}

// ‖Δf^∥‖ / ‖Δf‖ (Frobenius norms over the vertices, eq. 5–7): 0 for a harmonic map (eq. 8).
double relative_tangential_residual(const SurfaceMesh& s, const RowMatrixX3d& X) {
  RowMatrixX3d lap = RowMatrixX3d::Zero(X.rows(), 3);
  for (const auto h : s.halfedges()) {
    const int u = s.from_vertex_handle(h).idx(), v = s.to_vertex_handle(h).idx();
    lap.row(u) += cotangent_weight(s, h) * (X.row(v) - X.row(u));
  }
  double tangential = 0;
  for (int u = 0; u < X.rows(); ++u) {
    const Vector3d l = lap.row(u), f = X.row(u);
    tangential += (l - l.dot(f) * f).squaredNorm();
  }
  return std::sqrt(tangential) / lap.norm();
}

Vector3d centre_of_mass(const SurfaceMesh& s, const RowMatrixX3d& X) {
  Vector3d c = Vector3d::Zero();
  double total = 0;
  for (const auto f : s.faces()) {
    const auto h = s.halfedge_handle(f);
    const Vector3d a = point(s, s.from_vertex_handle(h)), b = point(s, s.to_vertex_handle(h));
    const Vector3d apex = point(s, s.to_vertex_handle(s.next_halfedge_handle(h)));
    const double area = 0.5 * (b - a).cross(apex - a).norm();
    for (const auto v : s.fv_range(f)) c += area / 3 * X.row(v.idx()).transpose();
    total += area;
  }
  return c / total;
}

// Per triangle, its share of the sphere's area (flat image triangle) over its share of the surface's.
Eigen::VectorXd area_ratios(const SurfaceMesh& s, const RowMatrixX3d& X) {
  const RowMatrixX3d V = positions(s);
  Eigen::VectorXd source(s.n_faces()), image(s.n_faces());
  for (const auto f : s.faces()) {
    std::vector<int> c;
    for (const auto v : s.fv_range(f)) c.push_back(v.idx());
    auto area = [&](const RowMatrixX3d& P) {
      return 0.5 * Vector3d(P.row(c[1]) - P.row(c[0])).cross(Vector3d(P.row(c[2]) - P.row(c[0]))).norm();
    };
    source[f.idx()] = area(V);
    image[f.idx()] = area(X);
  }
  return (image / image.sum()).cwiseQuotient(source / source.sum());
}

// The rotation R minimizing Σ |R x_u - y_u|² (Kabsch), applied to X.
RowMatrixX3d rotated_onto(const RowMatrixX3d& X, const RowMatrixX3d& Y) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(X.transpose() * Y, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() > 0 ? 1 : -1;
  const Eigen::Matrix3d R = svd.matrixV() * D * svd.matrixU().transpose();
  return X * R.transpose();
}

double max_row_distance(const RowMatrixX3d& X, const RowMatrixX3d& Y) {
  return (X - Y).rowwise().norm().maxCoeff();
}

}  // namespace

TEST(SphereMap, ConformalMapOfBallIsItsRadialProjectionUpToRotation) {
  const SurfaceMesh& surface = example_surface("ball");
  const RowMatrixX3d P = positions(surface).rowwise().normalized();
  const SphereMapResult r = map_with(surface, SphereMethod::Conformal);
  ASSERT_EQ(r.X.rows(), P.rows());
  // Angles between the images of vertex pairs are the radial projection's.
  const int n = static_cast<int>(P.rows());
  double worst = 0;
  for (int u = 0; u < n; ++u) {
    const int v = static_cast<int>((7919L * u + 13) % n);
    const double image = std::acos(std::clamp(r.X.row(u).dot(r.X.row(v)), -1.0, 1.0));
    const double radial = std::acos(std::clamp(P.row(u).dot(P.row(v)), -1.0, 1.0));
    worst = std::max(worst, std::abs(image - radial));
  }
  EXPECT_LT(worst, 1e-2);
  EXPECT_LT(max_row_distance(rotated_onto(r.X, P), P), 1e-2);
}

TEST(SphereMap, ImagesAreUnitVectorsWithMassCentreAtOrigin) {
  for (const SphereMethod method : {SphereMethod::Conformal, SphereMethod::Progressive, SphereMethod::Diffusion}) {
    const SurfaceMesh& surface = example_surface("peanut");
    const SphereMapResult r = map_with(surface, method);
    ASSERT_EQ(r.X.rows(), static_cast<int>(surface.n_vertices()));
    EXPECT_LT((r.X.rowwise().norm().array() - 1).abs().maxCoeff(), 1e-12) << r.method;
    EXPECT_LT(centre_of_mass(surface, r.X).norm(), method == SphereMethod::Diffusion ? 1e-4 : 1e-10) << r.method;
  }
}

TEST(SphereMap, ConformalFoldsNoTriangleOfTheExamples) {
  for (const std::string name : {"ellipsoid", "peanut", "starfish"}) {
    const SphereMapResult r = map_with(example_surface(name), SphereMethod::Conformal);
    EXPECT_EQ(r.folded_triangles, 0) << name;
    EXPECT_EQ(r.method, "conformal");
  }
}

TEST(SphereMap, ProgressiveDoesNotSqueezeThinArms) {
  // The starfish's arm tips: the conformal map shrinks their triangles exponentially in the arm's
  // length over its radius, the progressive embedding keeps every triangle's share of S² within a
  // bounded factor of its share of the surface.
  const SurfaceMesh& surface = example_surface("starfish");
  const SphereMapResult conformal = map_with(surface, SphereMethod::Conformal);
  const SphereMapResult progressive = map_with(surface, SphereMethod::Progressive);
  EXPECT_EQ(progressive.method, "progressive");
  EXPECT_EQ(progressive.folded_triangles, 0);
  const double conformal_min = area_ratios(surface, conformal.X).minCoeff();
  const Eigen::VectorXd ratios = area_ratios(surface, progressive.X);
  EXPECT_LT(conformal_min, 1e-5);
  EXPECT_GT(ratios.minCoeff(), 1e-2);
  EXPECT_LT(ratios.maxCoeff(), 1e2);
}

TEST(SphereMap, ReportedEnergyIsEquation2) {
  const SurfaceMesh& surface = example_surface("ellipsoid");
  const SphereMapResult r = map_with(surface, SphereMethod::Conformal);
  EXPECT_NEAR(r.harmonic_energy, energy_by_edges(surface, r.X), 1e-9 * r.harmonic_energy);
  // The Dirichlet energy ½∫|∇f|² of a map onto S² is at least the area it covers, 4π, with
  // equality for conformal maps; eq. 4's weights (no factor ½) make eq. 2 twice it: 8π.
  EXPECT_GT(r.harmonic_energy, 8 * M_PI * 0.98);
  EXPECT_LT(r.harmonic_energy, 8 * M_PI * 1.05);
}

TEST(SphereMap, DiffusionLowersTheEnergyAtEveryIteration) {
  SphereMapOptions options;
  options.method = SphereMethod::Diffusion;
  options.max_iterations = 3000;
  const SphereMapResult r = sphere_map(example_surface("peanut"), options);
  ASSERT_GT(r.iterations, 10);
  ASSERT_EQ(r.energies.size(), static_cast<size_t>(r.iterations));
  for (size_t i = 1; i < r.energies.size(); ++i) ASSERT_LE(r.energies[i], r.energies[i - 1]) << "iteration " << i;
  EXPECT_EQ(r.energies.back(), r.harmonic_energy);
}

TEST(SphereMap, DiffusionAndConformalAgreeUpToRotationAndAreHarmonic) {
  const SurfaceMesh& surface = example_surface("ellipsoid");
  const SphereMapResult conformal = map_with(surface, SphereMethod::Conformal);
  const SphereMapResult diffusion = map_with(surface, SphereMethod::Diffusion);
  EXPECT_EQ(diffusion.method, "diffusion");
  EXPECT_LT(diffusion.iterations, SphereMapOptions{}.max_iterations);
  EXPECT_EQ(diffusion.folded_triangles, 0);
  EXPECT_LT(max_row_distance(rotated_onto(diffusion.X, conformal.X), conformal.X), 0.05);
  EXPECT_NEAR(diffusion.harmonic_energy, conformal.harmonic_energy, 1e-2 * conformal.harmonic_energy);
  EXPECT_LT(relative_tangential_residual(surface, diffusion.X), 1e-2);
  EXPECT_LT(relative_tangential_residual(surface, conformal.X), 5e-2);
}

TEST(SphereMap, SameInputGivesBitwiseSameOutput) {
  const SurfaceMesh& surface = example_surface("starfish");
  for (const SphereMethod method : {SphereMethod::Conformal, SphereMethod::Progressive, SphereMethod::Diffusion}) {
    SphereMapOptions options;
    options.method = method;
    options.max_iterations = 200;
    const SphereMapResult a = sphere_map(surface, options), b = sphere_map(surface, options);
    EXPECT_TRUE(a.X == b.X) << a.method;
    EXPECT_EQ(a.iterations, b.iterations);
  }
}

TEST(SphereMap, RejectsSurfacesThatAreNotClosedGenusZero) {
  SurfaceMesh open = example_surface("ball");
  open.request_face_status();
  open.request_edge_status();
  open.request_vertex_status();
  open.delete_face(SurfaceMesh::FaceHandle(0), false);
  open.garbage_collection();
  EXPECT_THROW(sphere_map(open), std::invalid_argument);

  SurfaceMesh two;  // two disjoint tetrahedra's surfaces: V - E + F = 4
  for (int copy = 0; copy < 2; ++copy) {
    SurfaceMesh::VertexHandle v[4];
    for (int i = 0; i < 4; ++i)
      v[i] = two.add_vertex(SurfaceMesh::Point(copy * 3 + (i == 1), i == 2, i == 3));
    two.add_face(v[0], v[2], v[1]);
    two.add_face(v[0], v[1], v[3]);
    two.add_face(v[0], v[3], v[2]);
    two.add_face(v[1], v[2], v[3]);
  }
  EXPECT_THROW(sphere_map(two), std::invalid_argument);
}

TEST(SphereMapSharedData, FoldsNoTriangleOfAnySmallModel) {
  if (!std::filesystem::is_directory(shared_tets_dir())) GTEST_SKIP() << "shared data not found at " << shared_tets_dir();
  const auto meshes = shared_small_meshes();
  ASSERT_FALSE(meshes.empty());
  for (const auto& [name, mesh] : meshes) {
    const SurfaceMesh surface = boundary_of(mesh);
    for (const SphereMethod method : {SphereMethod::Conformal, SphereMethod::Progressive}) {
      const SphereMapResult r = map_with(surface, method);
      EXPECT_EQ(r.folded_triangles, 0) << name << " " << r.method;
      EXPECT_LT((r.X.rowwise().norm().array() - 1).abs().maxCoeff(), 1e-12) << name << " " << r.method;
      EXPECT_LT(centre_of_mass(surface, r.X).norm(), 1e-10) << name << " " << r.method;
    }
  }
}
