// SPDX-License-Identifier: GPL-3.0-or-later
// Input checks: each fault of a non-ball or broken mesh is caught and named, with the
// offending element in the file's numbering; valid meshes pass untouched.
#include <gtest/gtest.h>

#include <limits>
#include <string>

#include "ballmap/core/check.h"
#include "ballmap/core/error.h"
#include "ballmap/core/geometry.h"
#include "test_meshes.h"

using namespace ballmap;
using ballmap::testing::corner_tet;
using ballmap::testing::cube_grid;

namespace {

// Runs check_mesh and returns the fault message ("" when it passes).
std::string fault_of(TetMesh mesh, int base = 0) {
  try {
    check_mesh(mesh, "m.mesh", CheckOptions{base});
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("m.mesh: ", 0), 0u) << e.what();
    return e.fault();
  }
  return "";
}

#define EXPECT_FAULT(mesh, base, ...)                                                  \
  do {                                                                                 \
    const std::string f = fault_of(mesh, base);                                        \
    for (const char* word : {__VA_ARGS__}) EXPECT_NE(f.find(word), std::string::npos) \
        << "fault '" << f << "' lacks '" << word << "'";                               \
  } while (0)

// Two tets on opposite sides of triangle (0, 1, 2) (the valid base of several cases).
TetMesh bipyramid() {
  TetMesh m;
  m.V.resize(5, 3);
  m.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0.2, 0.2, 1, 0.2, 0.2, -1;
  m.T.resize(2, 4);
  m.T << 0, 1, 2, 3, 0, 2, 1, 4;
  return m;
}

}  // namespace

TEST(Check, ValidMeshesPassUnchanged) {
  for (const TetMesh& m : {corner_tet(), bipyramid(), cube_grid(3, 2, 2)}) {
    TetMesh copy = m;
    const CheckResult r = check_mesh(copy, "m.mesh");
    EXPECT_TRUE(r.warnings.empty());
    EXPECT_FALSE(r.reoriented);
    EXPECT_EQ(copy.V, m.V);
    EXPECT_EQ(copy.T, m.T);
    EXPECT_EQ(r.kept_vertices.size(), static_cast<size_t>(m.num_vertices()));
  }
}

TEST(Check, AllNegativeIsReorientedWithWarning) {
  TetMesh m = cube_grid(2, 2, 2);
  m.T.col(0).swap(m.T.col(3));
  ASSERT_LT(tet_volumes(m).maxCoeff(), 0);
  const CheckResult r = check_mesh(m, "m.mesh");
  EXPECT_TRUE(r.reoriented);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].find("reoriented"), std::string::npos);
  EXPECT_GT(tet_volumes(m).minCoeff(), 0);
}

TEST(Check, MixedOrientationNamesCountAndTet) {
  TetMesh m = cube_grid(2, 2, 2);
  m.T.row(3) = m.T.row(3)(Eigen::Vector4i(1, 0, 2, 3)).eval();
  m.T.row(7) = m.T.row(7)(Eigen::Vector4i(1, 0, 2, 3)).eval();
  EXPECT_FAULT(m, 1, "2 of 48 tets are negatively oriented", "tet 4");
}

TEST(Check, ZeroVolumeTet) {
  TetMesh m = corner_tet();
  m.V.row(3) << 0.5, 0.5, 0;
  EXPECT_FAULT(m, 0, "zero volume", "tet 0");
}

TEST(Check, RepeatedVertex) {
  TetMesh m = bipyramid();
  m.T(1, 3) = 0;
  EXPECT_FAULT(m, 1, "tet 2 uses vertex 1 twice");
}

TEST(Check, IndexOutOfRange) {
  TetMesh m = bipyramid();
  m.T(1, 2) = 5;
  EXPECT_FAULT(m, 1, "tet 2 refers to vertex 6", "out of range", "1..5");
  m.T(1, 2) = -1;
  EXPECT_FAULT(m, 0, "tet 1 refers to vertex -1");
}

TEST(Check, NonFiniteCoordinate) {
  TetMesh m = bipyramid();
  m.V(3, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FAULT(m, 1, "vertex 4 has a non-finite coordinate", "nan");
  m.V(3, 1) = std::numeric_limits<double>::infinity();
  EXPECT_FAULT(m, 1, "vertex 4", "inf");
}

TEST(Check, DuplicateTet) {
  TetMesh m = bipyramid();
  m.T.conservativeResize(3, 4);
  m.T.row(2) << 1, 2, 0, 3;  // the same vertex set as tet 0, another order
  EXPECT_FAULT(m, 0, "tet 0 and tet 2", "duplicate");
}

TEST(Check, UnreferencedVerticesDroppedWithWarning) {
  TetMesh m = bipyramid();
  m.V.conservativeResize(7, 3);
  m.V.row(5) << 9, 9, 9;
  m.V.row(6) << 8, 8, 8;
  // Put the unused ones first in the numbering: vertex 0 and 1 unused.
  TetMesh shifted = m;
  shifted.V << m.V.row(5), m.V.row(6), m.V.topRows(5);
  shifted.T = (m.T.array() + 2).matrix();
  const CheckResult r = check_mesh(shifted, "m.mesh", CheckOptions{1});
  EXPECT_EQ(shifted.num_vertices(), 5);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].find("dropped 2 vertices"), std::string::npos) << r.warnings[0];
  EXPECT_NE(r.warnings[0].find("vertex 1"), std::string::npos) << r.warnings[0];
  EXPECT_EQ(r.kept_vertices, (std::vector<int>{2, 3, 4, 5, 6}));
  EXPECT_EQ(shifted.V, m.V.topRows(5));
}

TEST(Check, MessagesUseFileNumberingAfterDroppingVertices) {
  // The crack of CoincidentVerticesMakeACrack below, behind one unused vertex: the
  // message must name the vertices as the file numbers them, not after the drop.
  TetMesh m = bipyramid();
  m.V.conservativeResize(6, 3);
  m.V.row(5) = m.V.row(2);
  m.T(1, 1) = 5;
  TetMesh shifted;
  shifted.V.resize(7, 3);
  shifted.V << 9, 9, 9, m.V;
  shifted.T = (m.T.array() + 1).matrix();
  EXPECT_FAULT(shifted, 1, "vertex 4 and vertex 7 have the same coordinates");
}

TEST(Check, CoincidentVerticesMakeACrack) {
  // Tet 1 uses a copy of vertex 2 instead of vertex 2: geometrically glued, not combinatorially.
  TetMesh m = bipyramid();
  m.V.conservativeResize(6, 3);
  m.V.row(5) = m.V.row(2);
  m.T(1, 1) = 5;
  EXPECT_FAULT(m, 0, "vertex 2 and vertex 5 have the same coordinates");
}

TEST(Check, TwoComponents) {
  TetMesh m = cube_grid(3, 1, 1, [](int i, int, int) { return i != 1; });
  EXPECT_FAULT(m, 1, "2 connected components", "tet 1");
}

TEST(Check, TriangleInThreeTets) {
  TetMesh m = bipyramid();
  m.V.conservativeResize(6, 3);
  m.V.row(5) << 0.1, 0.1, 2;
  m.T.conservativeResize(3, 4);
  m.T.row(2) << 0, 1, 2, 5;
  EXPECT_FAULT(m, 1, "triangle (1, 2, 3) is shared by 3 tets");
}

TEST(Check, OverlappingTetsOnOneSide) {
  TetMesh m = bipyramid();
  m.V.row(4) << 0.1, 0.3, 2;  // the second apex moved above the shared triangle
  m.T.row(1) << 0, 1, 2, 4;
  EXPECT_FAULT(m, 0, "tet 0 and tet 1 lie on the same side", "overlap");
}

TEST(Check, NonManifoldEdge) {
  // Two cubes touching along one edge only.
  TetMesh m = cube_grid(2, 2, 1, [](int i, int j, int) { return i == j; });
  EXPECT_FAULT(m, 0, "non-manifold edge");
}

TEST(Check, PinchedVertex) {
  // Two cubes touching at one corner only.
  TetMesh m = cube_grid(2, 2, 2, [](int i, int j, int k) { return (i == 0 && j == 0 && k == 0) || (i == 1 && j == 1 && k == 1); });
  EXPECT_FAULT(m, 0, "pinched at boundary vertex", "2 component");
}

TEST(Check, CavityHasTwoBoundarySurfaces) {
  TetMesh m = cube_grid(3, 3, 3, [](int i, int j, int k) { return !(i == 1 && j == 1 && k == 1); });
  EXPECT_FAULT(m, 1, "2 separate surfaces", "cavity");
}

TEST(Check, SolidTorusHasGenusOne) {
  TetMesh m = cube_grid(3, 3, 1, [](int i, int j, int) { return !(i == 1 && j == 1); });
  EXPECT_FAULT(m, 1, "Euler characteristic 0", "genus 1", "not a topological ball");
}

TEST(Check, EmptyMesh) {
  TetMesh m;
  EXPECT_FAULT(m, 0, "no tetrahedra");
}
