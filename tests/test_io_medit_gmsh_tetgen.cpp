// SPDX-License-Identifier: GPL-3.0-or-later
// Tests of the Medit (.mesh/.meshb), Gmsh (.msh 2.2/4.1) and TetGen (.node/.ele) readers
// and writers: round trips, hand-written files of each variant, and every malformed input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <unistd.h>

#include "../io/src/formats.h"
#include "ballmap/core/error.h"

namespace ballmap {
namespace {

namespace fs = std::filesystem;
using Reader = MeshFile (*)(const std::string&);

// A fresh folder per test, removed at the end.
class IoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("ballmap_io_mgt_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string file(const std::string& name, const std::string& contents) const {
    const std::string path = (dir_ / name).string();
    std::ofstream(path, std::ios::binary) << contents;
    return path;
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  fs::path dir_;
};

// The InputError message of reading `path`, or "" when it reads fine.
std::string read_error(Reader read, const std::string& path) {
  try {
    read(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

#define EXPECT_FAULT(read, path, words)                              \
  do {                                                               \
    const std::string message = read_error(read, path);              \
    EXPECT_NE(message.find(words), std::string::npos)                \
        << "expected '" << (words) << "' in '" << message << "'";    \
  } while (0)

// A k×k×k grid of cubes, each split into 6 positively oriented tets (Kuhn split),
// with coordinates that have no short decimal form.
TetMesh cube_mesh(int k) {
  TetMesh mesh;
  const int n = k + 1;
  mesh.V.resize(n * n * n, 3);
  auto id = [n](int i, int j, int l) { return (l * n + j) * n + i; };
  for (int l = 0; l < n; ++l)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        mesh.V.row(id(i, j, l)) << i / 3.0 + 0.1, j * std::numbers::pi / 7, l * 1e-3 / 3 - 2.0 / 7;
  const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  const bool odd[6] = {false, true, true, false, false, true};
  std::vector<Eigen::RowVector4i> tets;
  for (int l = 0; l < k; ++l)
    for (int j = 0; j < k; ++j)
      for (int i = 0; i < k; ++i)
        for (int p = 0; p < 6; ++p) {
          int c[3] = {i, j, l};
          Eigen::RowVector4i t;
          t[0] = id(c[0], c[1], c[2]);
          for (int s = 0; s < 3; ++s) {
            ++c[perms[p][s]];
            t[s + 1] = id(c[0], c[1], c[2]);
          }
          if (odd[p]) std::swap(t[2], t[3]);
          tets.push_back(t);
        }
  mesh.T.resize(static_cast<Eigen::Index>(tets.size()), 4);
  for (size_t t = 0; t < tets.size(); ++t) mesh.T.row(static_cast<Eigen::Index>(t)) = tets[t];
  return mesh;
}

// Bytes of a binary file, in native or swapped byte order.
class Bytes {
 public:
  explicit Bytes(bool swap = false) : swap_(swap) {}
  template <class T>
  Bytes& put(T v) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if (swap_) std::reverse(b, b + sizeof(T));
    data_.append(b, sizeof(T));
    return *this;
  }
  Bytes& text(const std::string& s) {
    data_ += s;
    return *this;
  }
  template <class T>
  void patch(size_t at, T v) {
    Bytes b(swap_);
    b.put(v);
    data_.replace(at, sizeof(T), b.str());
  }
  size_t size() const { return data_.size(); }
  const std::string& str() const { return data_; }

 private:
  bool swap_;
  std::string data_;
};

// The Medit Vertices of the two-tet mesh below (coordinates and a reference each).
const char* kTwoTets = R"(0 0 0 1
1 0 0 1
0 1 0 1
0 0 1 1
1 1 1 0
)";

void expect_two_tets(const MeshFile& f) {
  ASSERT_EQ(f.mesh.num_vertices(), 5);
  ASSERT_EQ(f.mesh.num_tets(), 2);
  EXPECT_EQ(f.mesh.V.row(4), Eigen::RowVector3d(1, 1, 1));
  EXPECT_EQ(f.mesh.V.row(1), Eigen::RowVector3d(1, 0, 0));
  EXPECT_EQ(f.mesh.T.row(0), Eigen::RowVector4i(0, 1, 2, 3));
  EXPECT_EQ(f.mesh.T.row(1), Eigen::RowVector4i(1, 2, 3, 4));
}

// ---------------------------------------------------------------- round trips

TEST_F(IoTest, MeditRoundTripIsExact) {
  MeshFile in;
  in.mesh = cube_mesh(3);
  in.mesh.V(0, 0) = 5e-324;
  in.mesh.V(1, 1) = -1.7976931348623157e308;
  in.mesh.V(2, 2) = 0.1 + 0.2;
  detail::write_medit(path("cube.mesh"), in);
  const MeshFile out = detail::read_medit(path("cube.mesh"));
  EXPECT_EQ(out.mesh.V, in.mesh.V);
  EXPECT_EQ(out.mesh.T, in.mesh.T);
  EXPECT_EQ(out.index_base, 1);
  EXPECT_TRUE(out.notes.empty());
}

TEST_F(IoTest, GmshRoundTripIsExact) {
  MeshFile in;
  in.mesh = cube_mesh(3);
  in.mesh.V(3, 0) = -0.0;
  in.mesh.V(4, 1) = 1.0 / 3;
  detail::write_gmsh41(path("cube.msh"), in);
  const MeshFile out = detail::read_gmsh(path("cube.msh"));
  EXPECT_EQ(out.mesh.V, in.mesh.V);
  EXPECT_EQ(out.mesh.T, in.mesh.T);
  EXPECT_EQ(out.index_base, 1);
  EXPECT_TRUE(out.notes.empty());
}

TEST_F(IoTest, WritersLeaveNoTemporaryFiles) {
  MeshFile in;
  in.mesh = cube_mesh(1);
  detail::write_medit(path("a.mesh"), in);
  detail::write_gmsh41(path("a.msh"), in);
  int files = 0;
  for ([[maybe_unused]] const auto& entry : fs::directory_iterator(dir_)) ++files;
  EXPECT_EQ(files, 2);
}

// ---------------------------------------------------------------- Medit ASCII

TEST_F(IoTest, MeditAsciiSkipsOtherSectionsAndNotesDroppedElements) {
  const std::string p = file("a.mesh", std::string(R"(# made by hand
MeshVersionFormatted 1
Dimension
3
Vertices
5
)") + kTwoTets + R"(Edges
1
1 2 0
Triangles # the boundary is normal
1
1 2 3 1
Corners 2 1 2
Normals
1
0.5 0.5 0.5
Tetrahedra
2
1 2 3 4 0
2 3 4 5 7
Hexahedra
1
1 2 3 4 5 1 2 3 0
End
)");
  const MeshFile f = detail::read_medit(p);
  expect_two_tets(f);
  EXPECT_EQ(f.index_base, 1);
  ASSERT_EQ(f.notes.size(), 1u);
  EXPECT_EQ(f.notes[0], "dropped 1 edge and 1 hexahedron (kept 2 tets)");
}

TEST_F(IoTest, MeditStoresIndicesAsGivenForTheCheckStage) {
  const std::string p = file("a.mesh",
                             "MeshVersionFormatted 2 Dimension 3 Vertices 1 nan 0 0 0 "
                             "Tetrahedra 1 0 1 9 -4 0 End");
  const MeshFile f = detail::read_medit(p);
  EXPECT_TRUE(std::isnan(f.mesh.V(0, 0)));
  EXPECT_EQ(f.mesh.T.row(0), Eigen::RowVector4i(-1, 0, 8, -5));
}

TEST_F(IoTest, MeditAcceptsExplicitPlusSigns) {
  const std::string p = file("a.mesh",
                             "MeshVersionFormatted 2 Dimension 3 Vertices 1 +1.5e+00 -2 +0 0 "
                             "Tetrahedra 1 +1 1 1 1 0 End");
  const MeshFile f = detail::read_medit(p);
  EXPECT_EQ(f.mesh.V.row(0), Eigen::RowVector3d(1.5, -2, 0));
  EXPECT_EQ(f.mesh.T(0, 0), 0);
}

TEST_F(IoTest, MeditSecondOrderTetsKeepTheirCorners) {
  const std::string p = file("a.mesh", std::string("MeshVersionFormatted 2\nDimension 3\nVertices\n5\n") +
                                           kTwoTets + "TetrahedraP2\n1\n1 2 3 4 5 5 5 5 5 5 0\nEnd\n");
  const MeshFile f = detail::read_medit(p);
  ASSERT_EQ(f.mesh.num_tets(), 1);
  EXPECT_EQ(f.mesh.T.row(0), Eigen::RowVector4i(0, 1, 2, 3));
  ASSERT_EQ(f.notes.size(), 1u);
  EXPECT_NE(f.notes[0].find("corner"), std::string::npos);
}

TEST_F(IoTest, MeditAsciiFaults) {
  const std::string head = "MeshVersionFormatted 2\nDimension 3\n";
  const std::string vertices = std::string("Vertices\n5\n") + kTwoTets;
  EXPECT_FAULT(detail::read_medit, file("empty.mesh", ""), "file is empty");
  EXPECT_FAULT(detail::read_medit, file("blank.mesh", "  \n\n"), "file is empty");
  EXPECT_FAULT(detail::read_medit, file("junk.mesh", "\x89PNG\r\n\x1a\n"),
               "not a Medit mesh: expected MeshVersionFormatted, found binary data");
  EXPECT_FAULT(detail::read_medit, file("text.mesh", "solid cube\n"),
               "not a Medit mesh: expected MeshVersionFormatted, found 'solid'");
  EXPECT_FAULT(detail::read_medit, file("v.mesh", "MeshVersionFormatted 9\n"),
               "unsupported MeshVersionFormatted 9");
  EXPECT_FAULT(detail::read_medit, file("kw.mesh", head + vertices + "Tetrahedrons\n1\n"),
               "line 10: unknown Medit keyword 'Tetrahedrons'");
  EXPECT_FAULT(detail::read_medit, file("nov.mesh", head + "Tetrahedra 0\nEnd\n"), "no Vertices section");
  EXPECT_FAULT(detail::read_medit, file("not.mesh", head + vertices + "Triangles 1 1 2 3 0\nEnd\n"),
               "no Tetrahedra section, only 1 triangle (a surface mesh?)");
  EXPECT_FAULT(detail::read_medit,
               file("trunc.mesh", head + vertices + "Tetrahedra\n5000\n1 2 3 4 0\n2 3 4"),
               "file ends inside the Tetrahedra section: read 1 of 5000 tetrahedra");
  EXPECT_FAULT(detail::read_medit, file("truncv.mesh", head + "Vertices\n3\n0 0 0 1\n"),
               "file ends inside the Vertices section: read 1 of 3 vertices");
  EXPECT_FAULT(detail::read_medit, file("early.mesh", head + vertices + "Tetrahedra\n3\n1 2 3 4 0\nEnd\n"),
               "the Tetrahedra section ends after 1 of 3 tetrahedra (found 'End')");
  EXPECT_FAULT(detail::read_medit, file("dim2.mesh", "MeshVersionFormatted 2\nDimension 2\n"),
               "line 2: Dimension 2 is not supported");
  EXPECT_FAULT(detail::read_medit, file("nodim.mesh", "MeshVersionFormatted 2\n" + vertices),
               "Vertices section before Dimension");
  EXPECT_FAULT(detail::read_medit, file("neg.mesh", head + "Vertices\n-5\n"), "negative Vertices count -5");
  EXPECT_FAULT(detail::read_medit, file("huge.mesh", head + "Vertices\n99999999999\n"),
               "Vertices count 99999999999 is too large");
  EXPECT_FAULT(detail::read_medit, file("absurd.mesh", head + vertices + "Tetrahedra\n2000000000\n1 2 3 4 0\n"),
               "read 1 of 2000000000 tetrahedra");
  EXPECT_FAULT(detail::read_medit, file("float.mesh", head + vertices + "Tetrahedra\n1\n1 2.5 3 4 0\n"),
               "line 12: expected a vertex index (an integer), found '2.5'");
  EXPECT_FAULT(detail::read_medit, file("coord.mesh", head + "Vertices\n1\n0 zero 0 1\n"),
               "expected a vertex coordinate, found 'zero'");
  EXPECT_FAULT(detail::read_medit, file("twice.mesh", head + vertices + vertices), "second Vertices section");
  EXPECT_FAULT(detail::read_medit, file("b.meshb", "MeshVersionFormatted 2\n"), "not a binary Medit mesh");
}

// ---------------------------------------------------------------- Medit binary

// A .meshb of the two-tet mesh, with a Triangles section and a keyword unknown to ballmap.
std::string two_tet_meshb(int version, bool swap) {
  Bytes b(swap);
  const bool wide_int = version == 4;
  const bool wide_pos = version >= 3;
  auto integer = [&](int64_t v) { wide_int ? b.put<int64_t>(v) : b.put<int32_t>(static_cast<int32_t>(v)); };
  size_t position_at = 0;
  auto keyword = [&](int32_t code) {
    if (position_at != 0)
      wide_pos ? b.patch<int64_t>(position_at, static_cast<int64_t>(b.size()))
               : b.patch<int32_t>(position_at, static_cast<int32_t>(b.size()));
    b.put<int32_t>(code);
    position_at = b.size();
    wide_pos ? b.put<int64_t>(0) : b.put<int32_t>(0);
  };
  b.put<int32_t>(1).put<int32_t>(version);
  keyword(3);
  b.put<int32_t>(3);
  keyword(4);
  integer(5);
  const double xyz[5][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}};
  for (const auto& p : xyz) {
    for (double x : p) version == 1 ? b.put<float>(static_cast<float>(x)) : b.put<double>(x);
    integer(1);
  }
  keyword(6);
  integer(1);
  for (int v : {1, 2, 3, 7}) integer(v);
  keyword(62);  // SolAtVertices: a table of unknown layout, skipped by position
  b.text("opaque bytes");
  keyword(8);
  integer(2);
  for (int v : {1, 2, 3, 4, 0, 2, 3, 4, 5, 0}) integer(v);
  keyword(5);
  integer(1);
  for (int v : {1, 2, 0}) integer(v);
  keyword(54);
  return b.str();
}

TEST_F(IoTest, MeditBinaryAllVersionsAndByteOrders) {
  for (int version = 1; version <= 4; ++version)
    for (bool swap : {false, true}) {
      SCOPED_TRACE("version " + std::to_string(version) + (swap ? " swapped" : " native"));
      const MeshFile f = detail::read_medit(file("a.meshb", two_tet_meshb(version, swap)));
      expect_two_tets(f);
      EXPECT_EQ(f.index_base, 1);
      ASSERT_EQ(f.notes.size(), 1u);
      EXPECT_EQ(f.notes[0], "dropped 1 edge (kept 2 tets)");
    }
}

TEST_F(IoTest, MeditBinaryFaults) {
  const std::string good = two_tet_meshb(2, false);
  std::string bad_version = good;
  bad_version[4] = 7;
  EXPECT_FAULT(detail::read_medit, file("v.meshb", bad_version), "unsupported .meshb version 7");
  std::string absurd = good;
  const int32_t huge = 2000000000;
  std::memcpy(&absurd[4 + 4 + 4 + 4 + 4 + 4 + 4], &huge, 4);  // the Vertices count
  EXPECT_FAULT(detail::read_medit, file("n.meshb", absurd),
               "file ends inside the Vertices section: read 9 of 2000000000 vertices");
  EXPECT_FAULT(detail::read_medit, file("t.meshb", good.substr(0, good.size() - 52)),
               "file ends inside the Tetrahedra section: read 1 of 2 tetrahedra");
  std::string dim2 = good;
  dim2[4 + 4 + 4 + 4] = 2;
  EXPECT_FAULT(detail::read_medit, file("d.meshb", dim2), "Dimension 2 is not supported");
}

// ---------------------------------------------------------------- Gmsh

const char* kGmsh22Ascii = R"($MeshFormat
2.2 0 8
$EndMeshFormat
$PhysicalNames
1
3 1 "solid"
$EndPhysicalNames
$Nodes
5
10 0 0 0
20 1 0 0
30 0 1 0
40 0 0 1
50 1 1 1
$EndNodes
$Elements
5
1 15 2 0 1 10
2 1 2 0 1 10 20
3 2 2 0 1 10 20 30
4 4 2 1 1 10 20 30 40
7 4 2 1 1 20 30 40 50
$EndElements
$NodeData
1
"a view $EndElements"
0
$EndNodeData
)";

TEST_F(IoTest, Gmsh22AsciiWithSparseTags) {
  const MeshFile f = detail::read_gmsh(file("a.msh", kGmsh22Ascii));
  expect_two_tets(f);
  EXPECT_EQ(f.index_base, 1);
  ASSERT_EQ(f.notes.size(), 1u);
  EXPECT_EQ(f.notes[0], "dropped 1 line, 1 triangle and 1 point (kept 2 tets)");
}

TEST_F(IoTest, Gmsh22SecondOrderTetKeepsCorners) {
  std::string nodes;
  for (int i = 1; i <= 10; ++i) nodes += std::to_string(i) + " " + std::to_string(i) + " 0 " + std::to_string(i % 3) + "\n";
  const MeshFile f = detail::read_gmsh(file(
      "a.msh", "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n10\n" + nodes +
                   "$EndNodes\n$Elements\n1\n1 11 0 4 3 2 1 5 6 7 8 9 10\n$EndElements\n"));
  ASSERT_EQ(f.mesh.num_tets(), 1);
  EXPECT_EQ(f.mesh.T.row(0), Eigen::RowVector4i(3, 2, 1, 0));
  ASSERT_EQ(f.notes.size(), 1u);
  EXPECT_EQ(f.notes[0], "kept the 4 corner nodes of 1 10-node tet (type 11)");
}

std::string gmsh22_binary(bool swap) {
  Bytes b(swap);
  b.text("$MeshFormat\n2.2 1 8\n").put<int32_t>(1).text("\n$EndMeshFormat\n$Nodes\n5\n");
  const double xyz[5][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}};
  for (int i = 0; i < 5; ++i) {
    b.put<int32_t>(100 + i);
    for (double x : xyz[i]) b.put<double>(x);
  }
  b.text("\n$EndNodes\n$Elements\n3\n");
  b.put<int32_t>(2).put<int32_t>(1).put<int32_t>(2);  // one triangle, two tags
  for (int v : {1, 0, 0, 100, 101, 102}) b.put<int32_t>(v);
  b.put<int32_t>(4).put<int32_t>(2).put<int32_t>(0);  // two tets, no tags
  for (int v : {2, 100, 101, 102, 103, 3, 101, 102, 103, 104}) b.put<int32_t>(v);
  b.text("\n$EndElements\n");
  return b.str();
}

TEST_F(IoTest, Gmsh22Binary) {
  for (bool swap : {false, true}) {
    const MeshFile f = detail::read_gmsh(file("b.msh", gmsh22_binary(swap)));
    expect_two_tets(f);
    ASSERT_EQ(f.notes.size(), 1u);
    EXPECT_EQ(f.notes[0], "dropped 1 triangle (kept 2 tets)");
  }
}

const char* kGmsh41Ascii = R"($MeshFormat
4.1 0 8
$EndMeshFormat
$PhysicalNames
1
3 1 "solid"
$EndPhysicalNames
$Entities
1 0 0 1
1 0 0 0 0
1 0 0 0 1 1 1 1 1 0
$EndEntities
$Nodes
2 5 1 5
0 1 0 1
1
0 0 0
3 1 1 4
2
3
4
5
1 0 0 0.1 0.2 0.3
0 1 0 0.1 0.2 0.3
0 0 1 0.1 0.2 0.3
1 1 1 0.1 0.2 0.3
$EndNodes
$Elements
2 3 1 3
0 1 15 1
1 1
3 1 4 2
2 1 2 3 4
3 2 3 4 5
$EndElements
)";

TEST_F(IoTest, Gmsh41AsciiWithEntitiesAndParametricNodes) {
  const MeshFile f = detail::read_gmsh(file("a.msh", kGmsh41Ascii));
  expect_two_tets(f);
  ASSERT_EQ(f.notes.size(), 1u);
  EXPECT_EQ(f.notes[0], "dropped 1 point (kept 2 tets)");
}

std::string gmsh41_binary(bool swap) {
  Bytes b(swap);
  b.text("$MeshFormat\n4.1 1 8\n").put<int32_t>(1).text("\n$EndMeshFormat\n");
  b.text("$Entities\n").put<uint64_t>(0).put<uint64_t>(0).put<uint64_t>(0).put<uint64_t>(1);
  b.put<int32_t>(1);
  for (int i = 0; i < 6; ++i) b.put<double>(i < 3 ? 0 : 1);
  b.put<uint64_t>(0).put<uint64_t>(0).text("\n$EndEntities\n");
  b.text("$Nodes\n").put<uint64_t>(1).put<uint64_t>(5).put<uint64_t>(7).put<uint64_t>(11);
  b.put<int32_t>(3).put<int32_t>(1).put<int32_t>(0).put<uint64_t>(5);
  for (uint64_t tag : {7, 8, 9, 10, 11}) b.put<uint64_t>(tag);
  const double xyz[5][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}};
  for (const auto& p : xyz)
    for (double x : p) b.put<double>(x);
  b.text("\n$EndNodes\n$Elements\n").put<uint64_t>(2).put<uint64_t>(3).put<uint64_t>(1).put<uint64_t>(3);
  b.put<int32_t>(1).put<int32_t>(1).put<int32_t>(1).put<uint64_t>(1);
  for (uint64_t v : {1, 7, 8}) b.put<uint64_t>(v);
  b.put<int32_t>(3).put<int32_t>(1).put<int32_t>(4).put<uint64_t>(2);
  for (uint64_t v : {2, 7, 8, 9, 10, 3, 8, 9, 10, 11}) b.put<uint64_t>(v);
  b.text("\n$EndElements\n");
  return b.str();
}

TEST_F(IoTest, Gmsh41Binary) {
  for (bool swap : {false, true}) {
    const MeshFile f = detail::read_gmsh(file("b.msh", gmsh41_binary(swap)));
    expect_two_tets(f);
    ASSERT_EQ(f.notes.size(), 1u);
    EXPECT_EQ(f.notes[0], "dropped 1 line (kept 2 tets)");
  }
}

TEST_F(IoTest, GmshFaults) {
  const std::string fmt = "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n";
  const std::string nodes = std::string("$Nodes\n5\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1\n5 1 1 1\n$EndNodes\n");
  EXPECT_FAULT(detail::read_gmsh, file("e.msh", ""), "file is empty");
  EXPECT_FAULT(detail::read_gmsh, file("j.msh", "solid cube\n"), "not a Gmsh mesh: expected $MeshFormat, found 'solid'");
  EXPECT_FAULT(detail::read_gmsh, file("v.msh", "$MeshFormat\n4 0 8\n$EndMeshFormat\n"),
               "unsupported MSH version 4 (ballmap reads 2.2 and 4.1");
  EXPECT_FAULT(detail::read_gmsh, file("t.msh", "$MeshFormat\n2.2 3 8\n$EndMeshFormat\n"),
               "file type 3 is neither 0 (ASCII) nor 1 (binary)");
  EXPECT_FAULT(detail::read_gmsh, file("n.msh", fmt + "$Elements\n0\n$EndElements\n"), "no $Nodes section");
  EXPECT_FAULT(detail::read_gmsh, file("m.msh", fmt + nodes), "no $Elements section");
  EXPECT_FAULT(detail::read_gmsh, file("u.msh", fmt + nodes + "$Elements\n1\n9 4 0 1 2 3 6\n$EndElements\n"),
               "element 9 refers to node 6, which $Nodes does not define");
  EXPECT_FAULT(detail::read_gmsh, file("k.msh", fmt + nodes + "$Elements\n1\n9 77 0 1 2 3 6\n$EndElements\n"),
               "line 14: unknown Gmsh element type 77");
  EXPECT_FAULT(detail::read_gmsh, file("s.msh", fmt + nodes + "$Elements\n1\n9 2 0 1 2 3\n$EndElements\n"),
               "no tetrahedra in $Elements, only 1 triangle");
  EXPECT_FAULT(detail::read_gmsh, file("o.msh", fmt + "$Comments\nnever closed\n"),
               "section $Comments is not closed by $EndComments");
  EXPECT_FAULT(detail::read_gmsh, file("c.msh", fmt + "$Nodes\n-1\n"), "negative number of nodes -1");
  EXPECT_FAULT(detail::read_gmsh, file("h.msh", fmt + "$Nodes\n99999999999\n"), "number of nodes 99999999999 is too large");
  EXPECT_FAULT(detail::read_gmsh, file("x.msh", fmt + "$Nodes\n2000000000\n1 0 0 0\n"),
               "unexpected end of file while reading a node tag");
  EXPECT_FAULT(detail::read_gmsh, file("d.msh", fmt + "$Nodes\n2\n1 0 0 0\n2 1 1 1\n$EndNodes\n"
                                                      "$Elements\n1\n1 4 0 1 2 1 2\n$EndElements\n$Nodes\n"),
               "second $Nodes section");
  EXPECT_FAULT(detail::read_gmsh, file("f.msh", fmt + "$Nodes\n1\n1 0 0 0\n$EndNode\n"),
               "expected $EndNodes, found '$EndNode'");
  EXPECT_FAULT(detail::read_gmsh, file("r.msh", fmt + "$Nodes\n2\n4 0 0 0\n4 1 1 1\n$EndNodes\n"
                                                      "$Elements\n1\n1 4 0 4 4 4 4\n$EndElements\n"),
               "node tag 4 appears twice in $Nodes");
  std::string absurd = gmsh41_binary(false);
  const uint64_t huge = uint64_t{1} << 40;
  std::memcpy(&absurd[absurd.find("$Nodes\n") + 7 + 8], &huge, 8);
  EXPECT_FAULT(detail::read_gmsh, file("b.msh", absurd), "number of nodes 1099511627776 is out of range");
  std::string big = gmsh22_binary(false);
  EXPECT_FAULT(detail::read_gmsh, file("t2.msh", big.substr(0, big.find("$EndNodes") - 20)),
               "file ends inside $Nodes: 5 entries announced, room for 4");
  std::string marker = gmsh41_binary(false);
  marker[20] = 2;
  EXPECT_FAULT(detail::read_gmsh, file("em.msh", marker), "byte 24: the endianness marker is 2, not 1");
}

// ---------------------------------------------------------------- TetGen

TEST_F(IoTest, TetgenZeroAndOneBased) {
  for (int base : {0, 1}) {
    SCOPED_TRACE("base " + std::to_string(base));
    std::string node = "# nodes\n5 3 1 1\n";
    const double xyz[5][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}};
    for (int i = 0; i < 5; ++i)
      node += std::to_string(i + base) + "  " + std::to_string(xyz[i][0]) + " " + std::to_string(xyz[i][1]) +
              " " + std::to_string(xyz[i][2]) + " 0.5 1  # attribute, marker\n";
    std::string ele = "2 4 1\n";
    ele += std::to_string(base) + " " + std::to_string(base) + " " + std::to_string(1 + base) + " " +
           std::to_string(2 + base) + " " + std::to_string(3 + base) + " 7\n";
    ele += std::to_string(1 + base) + " " + std::to_string(1 + base) + " " + std::to_string(2 + base) + " " +
           std::to_string(3 + base) + " " + std::to_string(4 + base) + " 7\n";
    file("m.node", node);
    const std::string ele_path = file("m.ele", ele);
    for (const std::string& given : {ele_path, path("m.node")}) {
      const MeshFile f = detail::read_tetgen(given);
      expect_two_tets(f);
      EXPECT_EQ(f.index_base, base);
      EXPECT_TRUE(f.notes.empty());
    }
  }
}

TEST_F(IoTest, TetgenTenNodeTets) {
  std::string node = "10 3 0 0\n";
  for (int i = 0; i < 10; ++i) node += std::to_string(i) + " " + std::to_string(i) + " 0 " + std::to_string(i % 3) + "\n";
  file("q.node", node);
  const MeshFile f = detail::read_tetgen(file("q.ele", "1 10 0\n0 3 2 1 0 4 5 6 7 8 9\n"));
  EXPECT_EQ(f.mesh.T.row(0), Eigen::RowVector4i(3, 2, 1, 0));
  ASSERT_EQ(f.notes.size(), 1u);
  EXPECT_EQ(f.notes[0], "kept the 4 corner nodes of 1 10-node tets");
}

TEST_F(IoTest, TetgenFaults) {
  const std::string node = "2 3 0 0\n0 0 0 0\n1 1 1 1\n";
  EXPECT_FAULT(detail::read_tetgen, file("lonely.node", node), "TetGen companion file '" + path("lonely.ele") + "' not found");
  file("a.ele", "1 4 0\n0 0 1 0 1\n");
  EXPECT_FAULT(detail::read_tetgen, file("a.node", "2 2 0 0\n"), "a.node: line 1: dimension 2 is not supported");
  EXPECT_FAULT(detail::read_tetgen, file("a.node", "2 3 0 0\n5 0 0 0\n"), "the first node index is 5");
  EXPECT_FAULT(detail::read_tetgen, file("a.node", "2 3 0 0\n0 0 0 0\n2 1 1 1\n"),
               "line 3: node index 2, expected 1 (TetGen numbers nodes consecutively)");
  EXPECT_FAULT(detail::read_tetgen, file("a.node", "3 3 0 0\n0 0 0 0\n1 1 1"),
               "file ends inside the node list: read 1 of 3 nodes");
  EXPECT_FAULT(detail::read_tetgen, file("a.node", "2 3 0 3\n"), "the number of boundary markers is 3, not 0 or 1");
  EXPECT_FAULT(detail::read_tetgen, file("a.node", ""), "a.node: file is empty");
  file("a.node", node);
  EXPECT_FAULT(detail::read_tetgen, file("a.ele", "1 5 0\n"), "5 nodes per tet; TetGen writes 4 or 10");
  EXPECT_FAULT(detail::read_tetgen, file("a.ele", "3 4 0\n0 0 1 0 1\n"), "file ends inside the tet list: read 1 of 3 tets");
  EXPECT_FAULT(detail::read_tetgen, file("a.ele", "1 4 0\n0 0 x 0 1\n"), "expected a node index (an integer), found 'x'");
}

// ---------------------------------------------------------------- robustness

// Reading must either succeed or throw InputError; anything else fails the test.
void expect_clean_outcome(Reader read, const std::string& path, const std::string& what) {
  try {
    read(path);
  } catch (const InputError&) {
  } catch (const std::exception& e) {
    ADD_FAILURE() << what << ": " << typeid(e).name() << ": " << e.what();
  }
}

struct Variant {
  const char* name;
  Reader read;
  std::string contents;
};

std::vector<Variant> small_files() {
  return {
      {"a.mesh", detail::read_medit,
       std::string("MeshVersionFormatted 2\nDimension 3\nVertices\n5\n") + kTwoTets +
           "Triangles\n1\n1 2 3 0\nTetrahedra\n2\n1 2 3 4 0\n2 3 4 5 0\nEnd\n"},
      {"a.meshb", detail::read_medit, two_tet_meshb(2, false)},
      {"a4.meshb", detail::read_medit, two_tet_meshb(4, true)},
      {"a22.msh", detail::read_gmsh, kGmsh22Ascii},
      {"b22.msh", detail::read_gmsh, gmsh22_binary(false)},
      {"a41.msh", detail::read_gmsh, kGmsh41Ascii},
      {"b41.msh", detail::read_gmsh, gmsh41_binary(false)},
  };
}

TEST_F(IoTest, EveryTruncationIsAnInputErrorOrAMesh) {
  for (const Variant& v : small_files())
    for (size_t n = 0; n < v.contents.size(); ++n)
      expect_clean_outcome(v.read, file(v.name, v.contents.substr(0, n)),
                           std::string(v.name) + " cut at " + std::to_string(n));
  const std::string node = "5 3 0 1\n0 0 0 0 1\n1 1 0 0 1\n2 0 1 0 1\n3 0 0 1 1\n4 1 1 1 0\n";
  const std::string ele = "2 4 0\n0 0 1 2 3\n1 1 2 3 4\n";
  for (size_t n = 0; n < node.size(); ++n) {
    file("t.ele", ele);
    expect_clean_outcome(detail::read_tetgen, file("t.node", node.substr(0, n)), "node cut at " + std::to_string(n));
  }
  for (size_t n = 0; n < ele.size(); ++n)
    expect_clean_outcome(detail::read_tetgen, file("t.ele", ele.substr(0, n)), "ele cut at " + std::to_string(n));
}

TEST_F(IoTest, RandomBytesAreAnInputError) {
  std::mt19937 rng(12345);
  std::uniform_int_distribution<int> byte(0, 255);
  // Random tails after valid headers reach the section parsers, not just the first check.
  const std::vector<std::pair<std::string, Reader>> heads = {
      {"", detail::read_medit},
      {"MeshVersionFormatted 2\nDimension 3\nVertices\n", detail::read_medit},
      {std::string("\x01\0\0\0\x02\0\0\0", 8), detail::read_medit},
      {"", detail::read_gmsh},
      {std::string("$MeshFormat\n2.2 1 8\n\x01\0\0\0\n$EndMeshFormat\n$Nodes\n", 47), detail::read_gmsh},
      {std::string("$MeshFormat\n4.1 1 8\n\x01\0\0\0\n$EndMeshFormat\n$Nodes\n", 47), detail::read_gmsh},
      {std::string("$MeshFormat\n4.1 1 8\n\x01\0\0\0\n$EndMeshFormat\n$Elements\n", 50), detail::read_gmsh},
      {"", detail::read_tetgen},
  };
  for (int trial = 0; trial < 200; ++trial)
    for (size_t h = 0; h < heads.size(); ++h) {
      std::string contents = heads[h].first;
      const int length = 1 + trial * 13 % 700;
      for (int i = 0; i < length; ++i) contents += static_cast<char>(byte(rng));
      const char* name = h < 3 ? (h == 2 ? "r.meshb" : "r.mesh") : h < 7 ? "r.msh" : "r.node";
      if (h == 7) file("r.ele", contents);
      const std::string p = file(name, contents);
      EXPECT_NE(read_error(heads[h].second, p), "") << "trial " << trial << " head " << h;
    }
}

// ---------------------------------------------------------------- shared data

std::string shared(const std::string& relative) {
  return std::string(BALLMAP_SHARED_DATA) + "/" + relative;
}

TEST(IoSharedData, BunnyMeditAndTetgenAgree) {
  if (!fs::exists(shared("tets/bunny_S.mesh"))) GTEST_SKIP() << "../shared/data not found";
  const MeshFile medit = detail::read_medit(shared("tets/bunny_S.mesh"));
  const MeshFile tetgen = detail::read_tetgen(shared("tets/bunny_S.ele"));
  EXPECT_EQ(medit.index_base, 1);
  EXPECT_EQ(tetgen.index_base, 0);
  EXPECT_TRUE(medit.notes.empty());
  EXPECT_GT(medit.mesh.num_tets(), 1000);
  EXPECT_EQ(medit.mesh.V, tetgen.mesh.V);
  EXPECT_EQ(medit.mesh.T, tetgen.mesh.T);
}

TEST(IoSharedData, BadFilesNameTheirFault) {
  if (!fs::exists(shared("bad"))) GTEST_SKIP() << "../shared/data not found";
  EXPECT_FAULT(detail::read_medit, shared("bad/empty.mesh"), "file is empty");
  EXPECT_FAULT(detail::read_medit, shared("bad/garbage.mesh"), "not a Medit mesh: expected MeshVersionFormatted");
  EXPECT_FAULT(detail::read_medit, shared("bad/truncated.mesh"), "file ends inside the Tetrahedra section: read ");
}

TEST_F(IoTest, SharedMeshesSurviveAGmshRoundTrip) {
  if (!fs::exists(shared("tets/bunny_S.mesh"))) GTEST_SKIP() << "../shared/data not found";
  const MeshFile in = detail::read_medit(shared("tets/bunny_S.mesh"));
  detail::write_gmsh41(path("bunny.msh"), in);
  const MeshFile out = detail::read_gmsh(path("bunny.msh"));
  EXPECT_EQ(out.mesh.V, in.mesh.V);
  EXPECT_EQ(out.mesh.T, in.mesh.T);
}

}  // namespace
}  // namespace ballmap
