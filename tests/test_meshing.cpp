// SPDX-License-Identifier: GPL-3.0-or-later
// Tetrahedralization with CGAL Mesh_3: the example shapes (implicit) and closed surfaces read from
// files, with the faults a surface file can have.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <string>
#include <vector>

#include "ballmap/core/boundary.h"
#include "ballmap/core/check.h"
#include "ballmap/core/error.h"
#include "ballmap/core/geometry.h"
#include "ballmap/examples/shapes.h"
#include "ballmap/io/implicit_mesher.h"
#include "ballmap/io/mesh_io.h"

using namespace ballmap;

namespace {

constexpr double kPi = std::numbers::pi;

// ---------------------------------------------------------------------------------------------
// Mesh properties

double min_tet_volume(const TetMesh& m) { return tet_volumes(m).minCoeff(); }

double min_dihedral_degrees(const TetMesh& m) { return dihedral_angles(m).minCoeff() * 180 / kPi; }

double mean_edge_length(const TetMesh& m) {
  double sum = 0;
  for (int t = 0; t < m.num_tets(); ++t)
    for (const auto& e : kTetEdges) sum += (m.V.row(m.T(t, e[0])) - m.V.row(m.T(t, e[1]))).norm();
  return sum / (6.0 * m.num_tets());
}

std::vector<int> boundary_vertex_indices(const TetMesh& m) { return boundary_vertices(boundary_faces(m.T)); }

// The mesh is a topological ball of positive tets: check_mesh accepts it without any repair.
void expect_valid_ball(TetMesh m, const std::string& name) {
  EXPECT_GT(min_tet_volume(m), 0) << name;
  CheckResult result;
  ASSERT_NO_THROW(result = check_mesh(m, name)) << name;
  EXPECT_TRUE(result.warnings.empty()) << name << ": " << result.warnings.front();
}

// Volume of {f < 0} by the midpoint rule on an n³ grid over the bounding cube.
double grid_volume(const ImplicitShape& shape, int n) {
  const double r = shape.bounding_radius, h = 2 * r / n;
  long inside = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const Eigen::Vector3d p = shape.center + Eigen::Vector3d(-r + (i + 0.5) * h, -r + (j + 0.5) * h, -r + (k + 0.5) * h);
        inside += shape.f(p) < 0;
      }
  return inside * h * h * h;
}

// ---------------------------------------------------------------------------------------------
// Example shapes

TEST(Examples, NamesAndUnknownName) {
  const std::vector<std::string> names = example_names();
  for (const char* name : {"ball", "ellipsoid", "peanut", "starfish"})
    EXPECT_NE(std::find(names.begin(), names.end(), name), names.end()) << name;
  try {
    example_shape("cube");
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'cube'"), std::string::npos) << e.what();
    for (const std::string& name : names) EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
  }
  EXPECT_THROW(make_example("cube"), InputError);
}

class ExampleShape : public ::testing::TestWithParam<std::string> {};

// Each example at its default size: a valid ball of 1k–5k vertices with good angles, its boundary
// on the implicit surface, its volume that of the solid.
TEST_P(ExampleShape, DefaultMeshIsAGoodBall) {
  const std::string name = GetParam();
  const ImplicitShape shape = example_shape(name);
  const TetMesh m = make_example(name);
  expect_valid_ball(m, name);
  EXPECT_GE(m.num_vertices(), 1000) << name;
  EXPECT_LE(m.num_vertices(), 5000) << name;
  EXPECT_GT(min_dihedral_degrees(m), 15) << name;

  // Boundary vertices are on {f = 0}: Mesh_3 bisects to 1e-6 of the bounding sphere and the
  // optimizers project moved boundary vertices back onto the surface.
  const double size = mean_edge_length(m);
  double worst = 0;
  for (int v : boundary_vertex_indices(m)) worst = std::max(worst, std::abs(shape.f(m.V.row(v).transpose())));
  EXPECT_LT(worst, 1e-3 * size) << name;

  // A grid estimate of the volume is good to about half a percent at 160³; the mesh, inscribed in
  // the curved surface, loses about 0.35·(size/curvature radius)² of it.
  const double reference = grid_volume(shape, 160);
  EXPECT_NEAR(total_volume(m), reference, 0.03 * reference) << name;
}

INSTANTIATE_TEST_SUITE_P(AllShapes, ExampleShape, ::testing::ValuesIn(example_names()),
                         [](const auto& info) { return info.param; });

// Convex shapes: the mesh is inscribed (vertices on the surface), so its volume is below the
// analytic one, by less than 0.6·size² relatively (measured: 0.34·size² for the ball, 0.39·size²
// for the ellipsoid, whose smallest curvature radius is 0.24).
TEST(Examples, ConvexVolumesMatchAnalytic) {
  const struct {
    const char* name;
    double volume;
  } shapes[] = {{"ball", 4 * kPi / 3}, {"ellipsoid", 4 * kPi / 3 * 1.5 * 1.0 * 0.6}};
  for (const auto& s : shapes) {
    const TetMesh m = make_example(s.name);
    const double deficit = 1 - total_volume(m) / s.volume, size = mean_edge_length(m);
    EXPECT_GT(deficit, 0) << s.name;
    EXPECT_LT(deficit, 0.6 * size * size) << s.name;
  }
}

TEST(Examples, BallVolumeErrorShrinksUnderRefinement) {
  const double exact = 4 * kPi / 3;
  const double coarse = std::abs(total_volume(make_example("ball", 0.24)) - exact);
  const double fine = std::abs(total_volume(make_example("ball", 0.12)) - exact);
  EXPECT_LT(fine, coarse / 2.5) << "second order: halving the size should divide the error by about 4";
}

TEST(Examples, MeshingIsDeterministic) {
  const TetMesh a = make_example("starfish"), b = make_example("starfish");
  ASSERT_EQ(a.num_vertices(), b.num_vertices());
  ASSERT_EQ(a.num_tets(), b.num_tets());
  EXPECT_TRUE(a.V == b.V);
  EXPECT_TRUE(a.T == b.T);
}

TEST(Examples, SizeSetsMeanEdgeLength) {
  for (double size : {0.1, 0.2}) EXPECT_NEAR(mean_edge_length(make_example("peanut", size)), size, 0.1 * size);
}

TEST(ImplicitMesher, RejectsBadOptions) {
  const ImplicitShape ball = example_shape("ball");
  ImplicitMeshingOptions o;
  for (double size : {0.0, -0.1}) {
    o.size = size;
    EXPECT_THROW(mesh_implicit(ball, o), std::invalid_argument) << size;
  }
  EXPECT_THROW(make_example("ball", -1), std::invalid_argument);
}

TEST(ImplicitMesher, WithoutOptimizationStillValid) {
  ImplicitMeshingOptions o;
  o.size = 0.2;
  o.optimize = false;
  expect_valid_ball(mesh_implicit(example_shape("peanut"), o), "peanut, no optimization");
}

// ---------------------------------------------------------------------------------------------
// Surfaces from files

using Points = std::vector<std::array<double, 3>>;
using Faces = std::vector<std::vector<int>>;

class SurfaceFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("ballmap_test_meshing_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string write_off(const std::string& name, const Points& points, const Faces& faces) {
    const std::string path = (dir_ / name).string();
    std::ofstream out(path);
    out.precision(17);
    out << "OFF\n" << points.size() << " " << faces.size() << " 0\n";
    for (const auto& p : points) out << p[0] << " " << p[1] << " " << p[2] << "\n";
    for (const auto& f : faces) {
      out << f.size();
      for (int v : f) out << " " << v;
      out << "\n";
    }
    return path;
  }

  std::string write_text(const std::string& name, const std::string& text) {
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << text;
    return path;
  }

  // Reads and expects an InputError naming the file and containing `fault`; returns the message.
  std::string expect_fault(const std::string& path, const std::string& fault) {
    try {
      read_mesh(path, coarse());
      ADD_FAILURE() << path << ": no InputError (expected \"" << fault << "\")";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), path);
      EXPECT_NE(std::string(e.what()).find(fault), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << "one line: " << e.what();
      return e.what();
    }
    return "";
  }

  static SurfaceMeshingOptions coarse() {
    SurfaceMeshingOptions o;
    o.cell_size = 0.2;
    return o;
  }

  std::filesystem::path dir_;
};

// The cube [x0, x0+s]³ as 12 outward triangles; vertex i has coordinates (bit 0, bit 1, bit 2) of i.
void add_cube(Points& points, Faces& faces, std::array<double, 3> origin = {0, 0, 0}, double side = 1) {
  const int base = static_cast<int>(points.size());
  for (int i = 0; i < 8; ++i)
    points.push_back({origin[0] + side * (i & 1), origin[1] + side * ((i >> 1) & 1), origin[2] + side * ((i >> 2) & 1)});
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    faces.push_back({base + q[0], base + q[1], base + q[2]});
    faces.push_back({base + q[0], base + q[2], base + q[3]});
  }
}

// Icosahedron subdivided `levels` times, projected onto the unit sphere, outward.
void add_icosphere(Points& points, Faces& faces, int levels) {
  const double t = (1 + std::sqrt(5.0)) / 2;
  Points p = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
              {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  Faces f = {{0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
             {11, 10, 2}, {10, 7, 6}, {7, 1, 8}, {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8},
             {3, 8, 9}, {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<int, int>, int> midpoint;
    auto mid = [&](int a, int b) {
      auto [it, inserted] = midpoint.try_emplace(std::minmax(a, b), static_cast<int>(p.size()));
      if (inserted) p.push_back({(p[a][0] + p[b][0]) / 2, (p[a][1] + p[b][1]) / 2, (p[a][2] + p[b][2]) / 2});
      return it->second;
    };
    Faces next;
    for (const auto& tri : f) {
      const int a = tri[0], b = tri[1], c = tri[2], ab = mid(a, b), bc = mid(b, c), ca = mid(c, a);
      next.insert(next.end(), {{a, ab, ca}, {b, bc, ab}, {c, ca, bc}, {ab, bc, ca}});
    }
    f = next;
  }
  const int base = static_cast<int>(points.size());
  for (auto q : p) {
    const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
    points.push_back({q[0] / n, q[1] / n, q[2] / n});
  }
  for (const auto& tri : f) faces.push_back({base + tri[0], base + tri[1], base + tri[2]});
}

double enclosed_volume(const Points& p, const Faces& faces) {
  double six = 0;
  for (const auto& f : faces) {
    const auto &a = p[f[0]], &b = p[f[1]], &c = p[f[2]];
    six += a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0]);
  }
  return six / 6;
}

// The volume enclosed by a triangle-only OFF file.
double enclosed_volume_of_off(const std::string& path) {
  std::ifstream in(path);
  std::string header;
  int num_points = 0, num_faces = 0, num_edges = 0;
  in >> header >> num_points >> num_faces >> num_edges;
  Points p(num_points);
  for (auto& q : p) in >> q[0] >> q[1] >> q[2];
  Faces f(num_faces, std::vector<int>(3));
  for (auto& tri : f) {
    int n = 0;
    in >> n >> tri[0] >> tri[1] >> tri[2];
  }
  return enclosed_volume(p, f);
}

bool has_note(const MeshFile& f, const std::string& text) {
  for (const std::string& n : f.notes)
    if (n.find(text) != std::string::npos) return true;
  return false;
}

// A cube's 12 edges and 8 corners are sharp features: protected, they stay in the mesh exactly,
// so the tets fill the cube (volume 1) and every corner is a mesh vertex.
TEST_F(SurfaceFiles, CubeKeepsItsEdgesAndCorners) {
  Points p;
  Faces f;
  add_cube(p, f);
  const MeshFile file = read_mesh(write_off("cube.off", p, f), coarse());
  const TetMesh& m = file.mesh;
  expect_valid_ball(m, "cube");
  EXPECT_NEAR(total_volume(m), 1.0, 1e-9);
  for (const auto& corner : p) {
    const Eigen::RowVector3d c(corner[0], corner[1], corner[2]);
    EXPECT_LT((m.V.rowwise() - c).rowwise().norm().minCoeff(), 1e-12) << "corner " << c;
  }
  int on_edges = 0;  // boundary vertices with two coordinates at 0 or 1
  for (int v : boundary_vertex_indices(m)) {
    int extreme = 0;
    for (int k = 0; k < 3; ++k) extreme += std::abs(m.V(v, k)) < 1e-12 || std::abs(m.V(v, k) - 1) < 1e-12;
    EXPECT_GE(extreme, 1) << "boundary vertex " << v << " is off the cube's faces";
    on_edges += extreme >= 2;
  }
  EXPECT_GT(on_edges, 8 + 12) << "the edges are split into several segments";
  EXPECT_TRUE(has_note(file, "12 sharp feature curves and 8 corners")) << file.notes.front();
  EXPECT_TRUE(has_note(file, "12 triangles")) << file.notes.front();
}

TEST_F(SurfaceFiles, CubeMeshIsDeterministic) {
  Points p;
  Faces f;
  add_cube(p, f);
  const std::string path = write_off("cube.off", p, f);
  const TetMesh a = read_mesh(path, coarse()).mesh;
  const TetMesh b = read_mesh(path, coarse()).mesh;
  EXPECT_TRUE(a.V == b.V && a.T == b.T);
}

// The mesh of a convex polyhedron, its vertices on the surface, is inscribed in it: it loses volume
// where the surface curves, relatively less than 0.6·size² here (as for the implicit ball).
void expect_inscribed_volume(const TetMesh& m, double enclosed) {
  const double deficit = 1 - total_volume(m) / enclosed, size = mean_edge_length(m);
  EXPECT_GT(deficit, 0);
  EXPECT_LT(deficit, 0.6 * size * size);
}

TEST_F(SurfaceFiles, IcosphereVolumeAndInwardOrientation) {
  Points p;
  Faces f;
  add_icosphere(p, f, 3);  // 1280 triangles
  const double volume = enclosed_volume(p, f);
  const MeshFile out = read_mesh(write_off("outward.off", p, f), coarse());
  expect_valid_ball(out.mesh, "icosphere");
  expect_inscribed_volume(out.mesh, volume);
  EXPECT_FALSE(has_note(out, "inward"));

  for (auto& tri : f) std::swap(tri[1], tri[2]);
  const MeshFile in = read_mesh(write_off("inward.off", p, f), coarse());
  expect_valid_ball(in.mesh, "inward icosphere");
  EXPECT_TRUE(has_note(in, "inward")) << in.notes.front();
  expect_inscribed_volume(in.mesh, volume);
}

TEST_F(SurfaceFiles, TargetVerticesAndAutomaticSize) {
  Points p;
  Faces f;
  add_icosphere(p, f, 2);
  const std::string path = write_off("sphere.off", p, f);
  SurfaceMeshingOptions o;
  o.target_vertices = 1500;
  const int n = read_mesh(path, o).mesh.num_vertices();
  EXPECT_GT(n, 1500 / 2);
  EXPECT_LT(n, 1500 * 2);
  const MeshFile automatic = read_mesh(path, {});
  EXPECT_GT(automatic.mesh.num_tets(), 10000);
  EXPECT_LT(automatic.mesh.num_tets(), 40000);
  EXPECT_TRUE(has_note(automatic, "automatic")) << automatic.notes.front();
}

TEST_F(SurfaceFiles, ObjQuadsAndStlAreRead) {
  Points p;
  Faces tris;
  add_cube(p, tris);
  std::string obj;
  for (const auto& q : p) obj += "v " + std::to_string(q[0]) + " " + std::to_string(q[1]) + " " + std::to_string(q[2]) + "\n";
  obj += "f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n";  // 1-based quads
  EXPECT_NEAR(total_volume(read_mesh(write_text("cube.obj", obj), coarse()).mesh), 1.0, 1e-9);

  std::string stl = "solid cube\n";  // every triangle with its own copies of the vertices
  for (const auto& t : tris) {
    stl += "facet normal 0 0 0\nouter loop\n";
    for (int v : t) stl += "vertex " + std::to_string(p[v][0]) + " " + std::to_string(p[v][1]) + " " + std::to_string(p[v][2]) + "\n";
    stl += "endloop\nendfacet\n";
  }
  stl += "endsolid cube\n";
  EXPECT_NEAR(total_volume(read_mesh(write_text("cube.stl", stl), coarse()).mesh), 1.0, 1e-9);
}

TEST_F(SurfaceFiles, ReadMeshDispatchesSurfaces) {
  Points p;
  Faces f;
  add_cube(p, f);
  EXPECT_NEAR(total_volume(read_mesh(write_off("cube.off", p, f), coarse()).mesh), 1.0, 1e-9);
}

// ---------------------------------------------------------------------------------------------
// Faults

TEST_F(SurfaceFiles, UnreadableFiles) {
  expect_fault((dir_ / "missing.off").string(), "cannot open");
  expect_fault(write_text("garbage.off", "this is not a mesh\n\x01\x02\x03"), "cannot read");
  expect_fault(write_text("empty.off", "OFF\n0 0 0\n"), "no faces");
  expect_fault(write_text("bad_index.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n"), "vertex that does not exist");
}

TEST_F(SurfaceFiles, OpenSurface) {
  Points p;
  Faces f;
  add_cube(p, f);
  f.pop_back();
  const std::string message = expect_fault(write_off("open.off", p, f), "not closed");
  EXPECT_NE(message.find("3 boundary edges"), std::string::npos) << message;
}

TEST_F(SurfaceFiles, TwoDisjointCubes) {
  Points p;
  Faces f;
  add_cube(p, f);
  add_cube(p, f, {3, 0, 0});
  const std::string message = expect_fault(write_off("two.off", p, f), "components");
  EXPECT_NE(message.find("2 connected components (12, 12 triangles)"), std::string::npos) << message;
}

TEST_F(SurfaceFiles, SelfIntersectingSurface) {
  // One cube, its corner (1, 1, 1) pulled through the bottom face.
  Points p;
  Faces f;
  add_cube(p, f);
  p[7] = {0.3, 0.3, -1};
  expect_fault(write_off("folded.off", p, f), "self-intersect");
}

TEST_F(SurfaceFiles, NonManifoldEdgeAndVertex) {
  Points p;
  Faces f;
  add_cube(p, f);
  add_cube(p, f, {1, 1, 0});  // shares the cube's edge x = y = 1
  expect_fault(write_off("edge.off", p, f), "non-manifold: 1 edge shared by more than two triangles");

  Points q;
  Faces g;
  add_cube(q, g);
  add_cube(q, g, {1, 1, 1});  // touches the cube at its corner (1, 1, 1)
  expect_fault(write_off("vertex.off", q, g), "non-manifold vertex 7 (0-based) at (1, 1, 1)");
}

TEST_F(SurfaceFiles, InconsistentOrientation) {
  Points p;
  Faces f;
  add_cube(p, f);
  std::swap(f[0][1], f[0][2]);
  expect_fault(write_off("flipped_face.off", p, f), "inconsistent orientation");
}

TEST_F(SurfaceFiles, DegenerateTriangle) {
  // A tetrahedron whose face (0, 1, 2) is split at the midpoint 4 of edge 0-1, closed by the
  // zero-area triangle (0, 1, 4).
  const Points p = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0.5, 0, 0}};
  const Faces f = {{0, 4, 2}, {4, 1, 2}, {0, 1, 4}, {1, 0, 3}, {0, 2, 3}, {1, 3, 2}};
  expect_fault(write_off("degenerate.off", p, f), "degenerate: 1 zero-area triangle, e.g. the triangle with vertices 0 1 4");
}

TEST(SurfaceMeshingOptions, RejectsBadValues) {
  SurfaceMeshingOptions o;
  o.cell_size = -1;
  EXPECT_THROW(read_mesh("unused.off", o), std::invalid_argument);
  o = {};
  o.feature_angle = 0;
  EXPECT_THROW(read_mesh("unused.off", o), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// Real models (../shared/data)

TEST(SharedSurfaces, FandiskVolumeAndFeatures) {
  const std::filesystem::path path = std::filesystem::path(BALLMAP_SHARED_DATA) / "surfaces" / "fandisk.off";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "shared data not found: " << path;
  SurfaceMeshingOptions o;
  o.cell_size = 0.06;
  const MeshFile file = read_mesh(path.string(), o);
  expect_valid_ball(file.mesh, "fandisk");
  const double enclosed = enclosed_volume_of_off(path.string());
  EXPECT_NEAR(total_volume(file.mesh), enclosed, 0.02 * enclosed);
  EXPECT_FALSE(has_note(file, " 0 sharp feature curves")) << file.notes.front();
}

}  // namespace
