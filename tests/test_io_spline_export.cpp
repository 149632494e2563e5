// SPDX-License-Identifier: GPL-3.0-or-later
// Spline volume exports of io/: MFEM NURBS mesh, ParaView .vts/.pvd, JSON and OpenVDB files are
// written and read back to the same spline or values; malformed files name the file and fault.
#include <bit>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <Eigen/LU>
#include <gtest/gtest.h>
#include <openvdb/openvdb.h>

#include "ballmap/core/error.h"
#include "ballmap/fit/cubed_sphere.h"
#include "ballmap/io/mfem_nurbs.h"
#include "ballmap/io/spline_json.h"
#include "ballmap/io/spline_vts.h"
#include "ballmap/io/vdb_writer.h"
#include "../io/src/base64.h"
#include "../io/src/xml_scan.h"
#include "mfem_test_splines.h"

using namespace ballmap;

namespace {

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("ballmap_export_" + name)).string();
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string write_text(const std::string& name, const std::string& text) {
  const std::string path = temp_path(name);
  std::ofstream(path) << text;
  return path;
}

void expect_same_spline(const Multipatch& a, const Multipatch& b) {
  ASSERT_EQ(a.patches.size(), b.patches.size());
  for (size_t p = 0; p < a.patches.size(); ++p) {
    for (int d = 0; d < 3; ++d) {
      EXPECT_EQ(a.patches[p].bases[d].degree(), b.patches[p].bases[d].degree());
      EXPECT_EQ(a.patches[p].bases[d].knots(), b.patches[p].bases[d].knots());
    }
    EXPECT_TRUE(a.patches[p].control == b.patches[p].control) << "patch " << p;  // bit for bit
  }
  ASSERT_EQ(a.interfaces.size(), b.interfaces.size());
  for (size_t i = 0; i < a.interfaces.size(); ++i) {
    EXPECT_EQ(a.interfaces[i].first, b.interfaces[i].first) << "interface " << i;
    EXPECT_EQ(a.interfaces[i].second, b.interfaces[i].second) << "interface " << i;
    EXPECT_EQ(a.interfaces[i].direction_map, b.interfaces[i].direction_map) << "interface " << i;
    EXPECT_EQ(a.interfaces[i].same_orientation, b.interfaces[i].same_orientation) << "interface " << i;
  }
  EXPECT_EQ(a.boundary, b.boundary);
}

template <class Read>
void expect_fault(Read read, const std::string& name, const std::string& text, const std::string& fault) {
  const std::string path = write_text(name, text);
  try {
    read(path);
    ADD_FAILURE() << name << ": read without error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_NE(e.fault().find(fault), std::string::npos) << name << ": " << e.what();
  }
  std::filesystem::remove(path);
}

// The number after `section` (its count line) in an MFEM file.
int section_count(const std::string& text, const std::string& section) {
  const size_t at = text.find("\n" + section + "\n");
  EXPECT_NE(at, std::string::npos) << section;
  return std::stoi(text.substr(at + section.size() + 2));
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return at == std::string::npos ? text : text.replace(at, from.size(), to);
}

}  // namespace

// --- MFEM NURBS mesh ---

TEST(MfemNurbs, CubedSphereRoundTripAndTopology) {
  const Multipatch mp = cubed_sphere_ball(3, 2);
  const std::string path = temp_path("ball.mesh");
  write_mfem_nurbs(path, mp);
  const std::string text = read_text(path);
  EXPECT_EQ(text.rfind("MFEM NURBS mesh v1.0\n", 0), 0u);
  // As mfem's data/ball-nurbs.mesh (the same seven-patch layout): 16 vertices, 32 edges, 6 quads.
  EXPECT_EQ(section_count(text, "elements"), 7);
  EXPECT_EQ(section_count(text, "boundary"), 6);
  EXPECT_EQ(section_count(text, "edges"), 32);
  EXPECT_EQ(section_count(text, "vertices"), 16);
  // Four knot-vector classes: the cube's three directions and the shells' radial one.
  std::istringstream edges(text.substr(text.find("\nedges\n") + 7));
  int n = 0, kv = 0, a = 0, b = 0, max_kv = -1;
  edges >> n;
  for (int e = 0; e < n; ++e) {
    edges >> kv >> a >> b;
    max_kv = std::max(max_kv, kv);
  }
  EXPECT_EQ(max_kv, 3);
  expect_same_spline(mp, read_mfem_nurbs(path));
  std::filesystem::remove(path);

  // MFEM keeps one knot vector per edge class: a patch refined alone cannot be written.
  Multipatch refined = mp;
  refined.patches[0].insert_knot(0, 0.25);
  EXPECT_THROW(write_mfem_nurbs(path, refined), std::invalid_argument);
  EXPECT_FALSE(std::filesystem::exists(path));
}

// Knot lines that are not symmetric on any axis, and shells that run against the knot vectors they
// share: every edge is listed from its lower vertex to its higher, the file reads back as the same
// spline, and the same file under another vertex numbering (rows high to low), which MFEM reads
// with a patch's knots reversed, is refused.
TEST(MfemNurbs, SkewedKnotsEdgesRunLowToHighAndMisnumberedFileIsRefused) {
  for (const Multipatch& mp : {cubed_sphere_ball(2, testing_splines::skewed_knots()), testing_splines::seven_skewed_reversed(3)}) {
    const std::string path = temp_path("skewed.mesh");
    write_mfem_nurbs(path, mp);
    const std::string text = read_text(path);
    std::istringstream edges(text.substr(text.find("\nedges\n") + 7));
    int n = 0, kv = 0, a = 0, b = 0;
    edges >> n;
    EXPECT_EQ(n, 32);
    for (int e = 0; e < n; ++e) {
      edges >> kv >> a >> b;
      EXPECT_LT(a, b) << "edge " << e;
    }
    expect_same_spline(mp, read_mfem_nurbs(path));
    expect_fault([](const std::string& p) { read_mfem_nurbs(p); }, "renumbered.mesh",
                 testing_splines::swap_vertex_labels(text, 0, 1), "MFEM evaluates it with the knot vector of patch");
    std::filesystem::remove(path);
  }
}

TEST(MfemNurbs, SinglePatchMatchesMfemCubeLayout) {
  const Multipatch mp = single_patch_ball(2, 3);
  const std::string path = temp_path("single.mesh");
  write_mfem_nurbs(path, mp);
  const std::string text = read_text(path);
  // mfem's data/cube-nurbs.mesh with the vertices numbered so that every edge runs from its lower
  // vertex to its higher (0 1 3 2 4 5 7 6): the element, its 6 outward faces from their lowest
  // vertex, the 12 edges in hex order.
  EXPECT_NE(text.find("elements\n1\n1 5 0 1 3 2 4 5 7 6\n"), std::string::npos);
  EXPECT_NE(text.find("boundary\n6\n1 3 0 4 6 2\n2 3 1 3 7 5\n3 3 0 1 5 4\n4 3 2 6 7 3\n5 3 0 2 3 1\n6 3 4 5 7 6\n"),
            std::string::npos);
  EXPECT_NE(text.find("edges\n12\n0 0 1\n1 1 3\n0 2 3\n1 0 2\n0 4 5\n1 5 7\n0 6 7\n1 4 6\n2 0 4\n2 1 5\n2 3 7\n2 2 6\n"),
            std::string::npos);
  EXPECT_NE(text.find("knotvectors\n3\n2 5 0 0 0 0.33333333333333331 0.66666666666666663 1 1 1\n"), std::string::npos);
  EXPECT_NE(text.find("controlpoints_cartesian\n"), std::string::npos);
  expect_same_spline(mp, read_mfem_nurbs(path));

  // Homogeneous control points with weight 1 read the same.
  const std::string homogeneous = write_text("homogeneous.mesh", replaced(text, "controlpoints_cartesian", "controlpoints"));
  expect_same_spline(mp, read_mfem_nurbs(homogeneous));
  std::filesystem::remove(homogeneous);

  const auto read = [](const std::string& p) { read_mfem_nurbs(p); };
  expect_fault(read, "header.mesh", replaced(text, "v1.0", "v2.0"), "not 'MFEM NURBS mesh v1.0'");
  expect_fault(read, "dim.mesh", replaced(text, "dimension\n3", "dimension\n2"), "dimension is not 3");
  expect_fault(read, "geom.mesh", replaced(text, "1 5 0 1", "1 4 0 1"), "not a hexahedron");
  expect_fault(read, "vertex.mesh", replaced(text, "1 5 0 1 3 2 4 5 7 6", "1 5 0 1 3 2 4 5 7 8"), "outside 0..7");
  expect_fault(read, "edgekv.mesh", replaced(text, "0 2 3\n", "1 2 3\n"), "different knot vectors");
  expect_fault(read, "edgedir.mesh", replaced(text, "0 2 3\n", "0 3 2\n"), "different knot vectors");
  expect_fault(read, "edgemissing.mesh", replaced(text, "edges\n12\n0 0 1\n", "edges\n11\n"), "no entry for edge 0-1");
  expect_fault(read, "boundary.mesh", replaced(text, "boundary\n6\n1 3 0 4 6 2\n", "boundary\n5\n"), "in no interface");
  expect_fault(read, "knots.mesh", replaced(text, "2 5 0 0 0 0.33333333333333331", "2 5 0 0 0.5 0.33333333333333331"),
               "knot vector 0");
  std::string weighted = text;
  weighted.replace(weighted.find(" 1\n", weighted.find("controlpoints_cartesian")), 3, " 0.5\n");
  expect_fault(read, "weight.mesh", weighted, "control point 0 has weight 0.5");
  expect_fault(read, "number.mesh", replaced(text, "vertices\n8", "vertices\neight"), "expected number of vertices");
  expect_fault(read, "section.mesh", replaced(text, "patches\n", "patchez\n"), "expected 'patches'");
  expect_fault(read, "short.mesh", text.substr(0, text.size() - 20), "end of file");
  expect_fault(read, "trailing.mesh", text + "7\n", "after the last patch");
  EXPECT_THROW(read_mfem_nurbs(temp_path("missing.mesh")), InputError);
  std::filesystem::remove(path);
}

// Two cubes side by side in MFEM's own style (comments, its attributes, boundary quads in any
// vertex order); the second has degree 2 along x, its own knot-vector class.
TEST(MfemNurbs, ReadsHandWrittenTwoPatchFile) {
  const std::string text =
      "MFEM NURBS mesh v1.0\n\n# two unit cubes along x\n\ndimension\n3\n\n"
      "elements\n2\n1 5 0 1 4 3 6 7 10 9\n2 5 1 2 5 4 7 8 11 10\n\n"
      "boundary\n10\n1 3 0 3 4 1\n1 3 1 4 5 2\n2 3 6 7 10 9\n2 3 7 8 11 10\n3 3 0 1 7 6\n3 3 1 2 8 7\n"
      "4 3 3 9 10 4\n4 3 4 10 11 5\n5 3 0 6 9 3\n6 3 2 5 11 8\n\n"
      "edges\n20\n# along x\n0 0 1\n0 3 4\n0 6 7\n0 9 10\n1 1 2\n1 4 5\n1 7 8\n1 10 11\n"
      "# along y\n2 0 3\n2 1 4\n2 2 5\n2 6 9\n2 7 10\n2 8 11\n# along z\n3 0 6\n3 1 7\n3 2 8\n3 3 9\n3 4 10\n3 5 11\n\n"
      "vertices\n12\n\npatches\n\n# patch 0\nknotvectors\n3\n1 2 0 0 1 1\n1 2 0 0 1 1\n1 2 0 0 1 1\n\n"
      "dimension\n3\n\ncontrolpoints_cartesian\n"
      "0 0 0 1\n1 0 0 1\n0 1 0 1\n1 1 0 1\n0 0 1 1\n1 0 1 1\n0 1 1 1\n1 1 1 1\n\n"
      "# patch 1\nknotvectors\n3\n2 3 0 0 0 1 1 1\n1 2 0 0 1 1\n1 2 0 0 1 1\n\ndimension\n3\n\ncontrolpoints\n"
      "1 0 0 1\n1.5 0 0 1\n2 0 0 1\n1 1 0 1\n1.5 1 0 1\n2 1 0 1\n"
      "1 0 1 1\n1.5 0 1 1\n2 0 1 1\n1 1 1 1\n1.5 1 1 1\n2 1 1 1\n";
  const std::string path = write_text("two.mesh", text);
  const Multipatch mp = read_mfem_nurbs(path);
  ASSERT_EQ(mp.patches.size(), 2u);
  EXPECT_EQ(mp.patches[1].bases[0].degree(), 2);
  EXPECT_EQ(mp.patches[1].control.row(1), Eigen::RowVector3d(1.5, 0, 0));
  ASSERT_EQ(mp.interfaces.size(), 1u);
  EXPECT_EQ(mp.interfaces[0].first, (PatchSide{0, Side::east}));
  EXPECT_EQ(mp.interfaces[0].second, (PatchSide{1, Side::west}));
  EXPECT_EQ(mp.interfaces[0].direction_map, (std::array<int, 3>{0, 1, 2}));
  EXPECT_EQ(mp.interfaces[0].same_orientation, (std::array<bool, 3>{false, true, true}));
  EXPECT_EQ(mp.boundary.size(), 10u);
  expect_same_spline(build_multipatch(mp.patches), mp);
  write_mfem_nurbs(path, mp);
  expect_same_spline(mp, read_mfem_nurbs(path));
  std::filesystem::remove(path);
}

// --- ParaView ---

namespace {

// The Float64 values of a binary DataArray as write_spline_vts writes them (UInt64 header).
std::vector<double> array_values(const detail::XmlElement& array) {
  detail::Base64Decoder decoder(array.text);
  const std::string header = decoder.read(8);
  uint64_t bytes = 0;
  std::memcpy(&bytes, header.data(), 8);
  const std::string data = decoder.read(bytes);
  std::vector<double> v(bytes / 8);
  std::memcpy(v.data(), data.data(), bytes);
  return v;
}

const detail::XmlElement* named(const detail::XmlElement& parent, const std::string& name) {
  for (const detail::XmlElement& c : parent.children)
    if (c.attribute("Name") && *c.attribute("Name") == name) return &c;
  return nullptr;
}

}  // namespace

TEST(SplineVts, SampleParametersHitEveryBreakpoint) {
  const std::vector<double> t = sample_parameters(BSplineBasis::uniform(2, 2), 4);
  EXPECT_EQ(t, (std::vector<double>{0, 0.125, 0.25, 0.375, 0.5, 0.625, 0.75, 0.875, 1}));
  EXPECT_THROW(sample_parameters(BSplineBasis::uniform(2, 2), 0), std::invalid_argument);
}

TEST(SplineVts, PatchesCarryJacobianAndErrorAndParseBack) {
  const Multipatch mp = cubed_sphere_ball(2, 2);
  const std::filesystem::path dir = temp_path("vts");
  std::filesystem::create_directories(dir);
  SplineVtsOptions opts;
  opts.samples_per_element = 3;
  opts.error = [](int patch, const RowMatrixX3d& uvw, const RowMatrixX3d& x) {
    std::vector<double> e;
    for (Eigen::Index s = 0; s < uvw.rows(); ++s)
      e.push_back((x.row(s).transpose() - cubed_sphere_map(patch, uvw.row(s).transpose())).norm());
    return e;
  };
  const std::vector<std::string> written = write_spline_vts((dir / "spline.pvd").string(), mp, opts);
  EXPECT_EQ(written.size(), 2 * mp.patches.size() + 2);
  for (const std::string& f : written) EXPECT_TRUE(std::filesystem::exists(f)) << f;

  const std::string pvd_text = read_text((dir / "spline.pvd").string());
  const detail::XmlDocument pvd = detail::parse_xml("spline.pvd", pvd_text);
  ASSERT_EQ(pvd.root.child("Collection")->children.size(), mp.patches.size());
  EXPECT_EQ(*pvd.root.child("Collection")->children[3].attribute("file"), "spline-patch3.vts");

  for (int p : {0, 3}) {
    const TensorVolume& V = mp.patches[p];
    const std::string text = read_text((dir / ("spline-patch" + std::to_string(p) + ".vts")).string());
    const detail::XmlDocument doc = detail::parse_xml("patch.vts", text);
    EXPECT_EQ(*doc.root.attribute("type"), "StructuredGrid");
    EXPECT_EQ(*doc.root.attribute("byte_order"), std::endian::native == std::endian::little ? "LittleEndian" : "BigEndian");
    const detail::XmlElement* piece = doc.root.child("StructuredGrid")->child("Piece");
    EXPECT_EQ(*piece->attribute("Extent"), "0 6 0 6 0 6");  // 2 elements x 3 samples
    const std::vector<double> xyz = array_values(*piece->child("Points")->child("DataArray"));
    const detail::XmlElement* data = piece->child("PointData");
    const std::vector<double> det = array_values(*named(*data, "detJ"));
    const std::vector<double> scaled = array_values(*named(*data, "scaled_jacobian"));
    const std::vector<double> error = array_values(*named(*data, "error"));
    ASSERT_EQ(det.size(), 343u);
    ASSERT_EQ(xyz.size(), 3 * 343u);
    ASSERT_EQ(error.size(), 343u);
    const std::vector<double> t = sample_parameters(V.bases[0], 3);
    for (int k = 0; k < 7; ++k)
      for (int j = 0; j < 7; ++j)
        for (int i = 0; i < 7; ++i) {
          const int s = i + 7 * (j + 7 * k);
          const Eigen::Vector3d uvw(t[i], t[j], t[k]);
          const Eigen::Matrix3d J = V.jacobian(uvw);
          EXPECT_EQ(det[s], J.determinant()) << "patch " << p << " sample " << s;
          EXPECT_NEAR(scaled[s], J.determinant() / (J.col(0).norm() * J.col(1).norm() * J.col(2).norm()), 1e-15);
          EXPECT_GT(scaled[s], 0);
          EXPECT_EQ(Eigen::Vector3d(xyz[3 * s], xyz[3 * s + 1], xyz[3 * s + 2]), V.point(uvw));
          EXPECT_NEAR(error[s], (V.point(uvw) - cubed_sphere_map(p, uvw)).norm(), 1e-15);
          EXPECT_LT(error[s], 0.05);
        }
    const std::string net_text = read_text((dir / ("spline-net" + std::to_string(p) + ".vts")).string());
    const detail::XmlDocument net = detail::parse_xml("net.vts", net_text);
    const detail::XmlElement* net_piece = net.root.child("StructuredGrid")->child("Piece");
    EXPECT_EQ(*net_piece->attribute("Extent"), "0 3 0 3 0 3");
    const std::vector<double> control = array_values(*net_piece->child("Points")->child("DataArray"));
    ASSERT_EQ(control.size(), 3u * V.control.rows());
    for (Eigen::Index r = 0; r < V.control.rows(); ++r)
      EXPECT_EQ(Eigen::Vector3d(control[3 * r], control[3 * r + 1], control[3 * r + 2]),
                Eigen::Vector3d(V.control.row(r).transpose()));
  }
  EXPECT_FALSE(named(*detail::parse_xml("p.vts", read_text(written[0])).root.child("StructuredGrid")->child("Piece")->child("PointData"), "nothing"));
  std::filesystem::remove_all(dir);
}

// --- JSON ---

TEST(SplineJson, RoundTripAndFaults) {
  for (const Multipatch& mp : {cubed_sphere_ball(3, 2), single_patch_ball(2, 3)}) {
    const std::string path = temp_path("spline.json");
    write_spline_json(path, mp);
    expect_same_spline(mp, read_spline_json(path));
    std::filesystem::remove(path);
  }
  const std::string path = temp_path("cube.json");
  write_spline_json(path, single_patch_ball(1, 1));
  const std::string text = read_text(path);
  std::filesystem::remove(path);
  EXPECT_NE(text.find("\"knots\":[[0.0,0.0,1.0,1.0],"), std::string::npos) << text;
  const auto read = [](const std::string& p) { read_spline_json(p); };
  expect_fault(read, "notjson.json", text.substr(0, text.size() / 2), "not JSON");
  expect_fault(read, "format.json", replaced(text, "ballmap-multipatch", "other"), "format is not");
  expect_fault(read, "version.json", replaced(text, "\"version\":1", "\"version\":2"), "version is not 1");
  expect_fault(read, "degree.json", replaced(text, "\"degrees\":[1,1,1]", "\"degrees\":[1,1]"), "\"degrees\" has 2 entries");
  expect_fault(read, "knots.json", replaced(text, "[0.0,0.0,1.0,1.0]", "[0.0,1.0,0.0,1.0]"), "patch 0 direction 0");
  expect_fault(read, "point.json", replaced(text, "\"control_points\":[[", "\"control_points\":[[\"x\","), "control point 0");
  expect_fault(read, "count.json", replaced(text, "\"control_points\":[[", "\"control_points\":[[0,0,0],["),
               "\"control_points\" has 9 entries, expected 8");
  expect_fault(read, "side.json", replaced(text, "\"side\":1", "\"side\":7"), "boundary entry 0: side 7 is not 1..6");
  expect_fault(read, "patch.json", replaced(text, "\"patch\":0", "\"patch\":1"), "patch 1 does not exist");
  expect_fault(read, "missing.json", replaced(text, "\"boundary\":", "\"boundaries\":"), "has no \"boundary\"");
  const Multipatch two = cubed_sphere_ball(1, 1);
  const std::string two_path = temp_path("two.json");
  write_spline_json(two_path, two);
  const std::string two_text = read_text(two_path);
  std::filesystem::remove(two_path);
  expect_fault(read, "perm.json", replaced(two_text, "\"direction_map\":[", "\"direction_map\":[0,0,0],\"x\":["),
               "not a permutation");
  EXPECT_THROW(read_spline_json(temp_path("absent.json")), InputError);
}

// --- OpenVDB ---

TEST(VdbWriter, BallSampledFieldReadsBack) {
  // The map x -> (2x, x_y, -x_z) sampled on [-1,1]³ with 17 nodes per axis, active inside the ball.
  SampledVectorField field;
  const int n = 17;
  field.voxel_size = 2.0 / (n - 1);
  field.origin = Eigen::Vector3d::Constant(-1);
  field.dims = {n, n, n};
  size_t inside = 0;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const Eigen::Vector3d x = field.origin + field.voxel_size * Eigen::Vector3d(i, j, k);
        field.values.emplace_back(2 * x.x(), x.y(), -x.z());
        field.active.push_back(x.norm() <= 1);
        inside += field.active.back();
      }
  const std::string path = temp_path("field.vdb");
  write_vdb_vector_grid(path, "inverse_map", field);

  openvdb::initialize();
  openvdb::io::File file(path);
  file.open();
  openvdb::GridBase::Ptr base = file.readGrid("inverse_map");
  file.close();
  const auto grid = openvdb::gridPtrCast<openvdb::Vec3DGrid>(base);
  ASSERT_TRUE(grid);
  EXPECT_EQ(grid->activeVoxelCount(), inside);
  EXPECT_EQ(grid->getVectorType(), openvdb::VEC_CONTRAVARIANT_ABSOLUTE);
  EXPECT_DOUBLE_EQ(grid->voxelSize()[0], field.voxel_size);
  const openvdb::Vec3DGrid::ConstAccessor acc = grid->getConstAccessor();
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const size_t s = i + n * (j + n * k);
        const openvdb::Coord ijk(i, j, k);
        ASSERT_EQ(acc.isValueOn(ijk), field.active[s]) << i << " " << j << " " << k;
        const openvdb::Vec3d world = grid->indexToWorld(ijk);
        const Eigen::Vector3d x = field.origin + field.voxel_size * Eigen::Vector3d(i, j, k);
        EXPECT_NEAR((Eigen::Vector3d(world[0], world[1], world[2]) - x).norm(), 0, 1e-15);
        if (!field.active[s]) continue;
        const openvdb::Vec3d v = acc.getValue(ijk);
        EXPECT_EQ(Eigen::Vector3d(v[0], v[1], v[2]), field.values[s]);
      }
  std::filesystem::remove(path);

  field.active.pop_back();
  EXPECT_THROW(write_vdb_vector_grid(path, "f", field), std::invalid_argument);
  EXPECT_FALSE(std::filesystem::exists(path));
}
