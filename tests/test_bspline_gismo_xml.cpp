// SPDX-License-Identifier: GPL-3.0-or-later
// G+Smo XML: write -> read returns the same knots, degrees, control points (bit for bit) and
// topology; a G+Smo-style file with its own ids reads; malformed files are rejected with a
// message naming the file and the fault.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "ballmap/core/error.h"
#include "ballmap/fit/cubed_sphere.h"
#include "ballmap/io/gismo_xml.h"

using namespace ballmap;

namespace {

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("ballmap_gismo_" + name)).string();
}

std::string write_text(const std::string& name, const std::string& text) {
  const std::string path = temp_path(name);
  std::ofstream(path) << text;
  return path;
}

// One trilinear unit cube patch as G+Smo writes them (its own spacing and ids), `coefs` and
// `interfaces` replaceable to make faults.
std::string two_cubes(const std::string& coefs1 = "0 0 0 1 0 0 0 1 0 1 1 0 0 0 1 1 0 1 0 1 1 1 1 1",
                      const std::string& interfaces = "3 2 4 1 0 1 2 0 1 1") {
  const std::string basis =
      "  <Basis type=\"TensorBSplineBasis3\">\n"
      "   <Basis type=\"BSplineBasis\" index=\"0\"><KnotVector degree=\"1\">0.00000   0.00000  1.0 1</KnotVector></Basis>\n"
      "   <Basis type=\"BSplineBasis\" index=\"1\"><KnotVector degree=\"1\">0 0 1 1</KnotVector></Basis>\n"
      "   <Basis type=\"BSplineBasis\" index=\"2\"><KnotVector degree=\"1\">0 0 1 1</KnotVector></Basis>\n"
      "  </Basis>\n";
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<xml>\n"
         " <Geometry type=\"TensorBSpline3\" id=\"3\">\n" + basis + "  <coefs geoDim=\"3\">" + coefs1 + "</coefs>\n </Geometry>\n"
         " <Geometry type=\"TensorBSpline3\" id=\"4\">\n" + basis +
         "  <coefs geoDim=\"3\">1 0 0 2 0 0 1 1 0 2 1 0 1 0 1 2 0 1 1 1 1 2 1 1</coefs>\n </Geometry>\n"
         " <MultiPatch parDim=\"3\" id=\"9\">\n  <patches type=\"id_range\">3 4</patches>\n"
         "  <interfaces>" + interfaces + "</interfaces>\n"
         "  <boundary>3 1 3 3 3 4 3 5 3 6 4 2 4 3 4 4 4 5 4 6</boundary>\n </MultiPatch>\n</xml>\n";
}

void expect_fault(const std::string& name, const std::string& text, const std::string& fault) {
  const std::string path = write_text(name, text);
  try {
    read_gismo_xml(path);
    ADD_FAILURE() << name << ": read without error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(e.fault().find(fault), std::string::npos) << name << ": " << e.what();
  }
  std::filesystem::remove(path);
}

}  // namespace

TEST(GismoXml, RoundTripIsBitForBit) {
  for (int p : {1, 3}) {
    const Multipatch mp = cubed_sphere_ball(p, 3);  // knots 1/3, 2/3 need all 17 digits
    const std::string path = temp_path("roundtrip.xml");
    write_gismo_xml(path, mp);
    const Multipatch back = read_gismo_xml(path);
    std::filesystem::remove(path);
    ASSERT_EQ(back.patches.size(), mp.patches.size());
    for (size_t i = 0; i < mp.patches.size(); ++i) {
      for (int d = 0; d < 3; ++d) {
        EXPECT_EQ(back.patches[i].bases[d].degree(), mp.patches[i].bases[d].degree());
        EXPECT_EQ(back.patches[i].bases[d].knots(), mp.patches[i].bases[d].knots());
      }
      EXPECT_TRUE(back.patches[i].control == mp.patches[i].control) << "patch " << i;
    }
    ASSERT_EQ(back.interfaces.size(), mp.interfaces.size());
    for (size_t i = 0; i < mp.interfaces.size(); ++i) {
      EXPECT_EQ(back.interfaces[i].first, mp.interfaces[i].first);
      EXPECT_EQ(back.interfaces[i].second, mp.interfaces[i].second);
      EXPECT_EQ(back.interfaces[i].direction_map, mp.interfaces[i].direction_map);
      EXPECT_EQ(back.interfaces[i].same_orientation, mp.interfaces[i].same_orientation);
    }
    EXPECT_EQ(back.boundary, mp.boundary);
  }
}

TEST(GismoXml, WritesGismoLayout) {
  const std::string path = temp_path("layout.xml");
  write_gismo_xml(path, single_patch_ball(2, 1));
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::filesystem::remove(path);
  EXPECT_NE(text.find("<Geometry type=\"TensorBSpline3\" id=\"0\">"), std::string::npos);
  EXPECT_NE(text.find("<Basis type=\"TensorBSplineBasis3\">"), std::string::npos);
  EXPECT_NE(text.find("<Basis type=\"BSplineBasis\" index=\"2\">"), std::string::npos);
  EXPECT_NE(text.find("<KnotVector degree=\"2\">0 0 0 1 1 1</KnotVector>"), std::string::npos);
  EXPECT_NE(text.find("<coefs geoDim=\"3\">"), std::string::npos);
  EXPECT_NE(text.find("<MultiPatch parDim=\"3\" id=\"1\">"), std::string::npos);
  EXPECT_NE(text.find("<patches type=\"id_range\">0 0</patches>"), std::string::npos);
  EXPECT_NE(text.find("<boundary>\n0 1\n0 2\n0 3\n0 4\n0 5\n0 6\n  </boundary>"), std::string::npos);
  EXPECT_EQ(text.find("<interfaces>"), std::string::npos);  // none for one patch
}

TEST(GismoXml, ReadsGismoStyleIdsAndMatchesTopology) {
  const std::string path = write_text("two_cubes.xml", two_cubes());
  const Multipatch mp = read_gismo_xml(path);
  std::filesystem::remove(path);
  ASSERT_EQ(mp.patches.size(), 2u);
  EXPECT_EQ(mp.patches[0].bases[0].knots(), (std::vector<double>{0, 0, 1, 1}));
  EXPECT_EQ(mp.patches[1].control.row(1), Eigen::RowVector3d(2, 0, 0));
  ASSERT_EQ(mp.interfaces.size(), 1u);
  EXPECT_EQ(mp.interfaces[0].first, (PatchSide{0, Side::east}));
  EXPECT_EQ(mp.interfaces[0].second, (PatchSide{1, Side::west}));
  EXPECT_EQ(mp.boundary.size(), 10u);
  // The topology read agrees with the one found from the control nets.
  const Multipatch found = build_multipatch(mp.patches);
  ASSERT_EQ(found.interfaces.size(), 1u);
  EXPECT_EQ(found.interfaces[0].direction_map, mp.interfaces[0].direction_map);
  EXPECT_EQ(found.interfaces[0].same_orientation, mp.interfaces[0].same_orientation);
  EXPECT_EQ(found.boundary, mp.boundary);
}

TEST(GismoXml, RejectsMalformedFiles) {
  const std::string good = two_cubes();
  expect_fault("truncated.xml", good.substr(0, good.size() / 2), "not well-formed XML");
  expect_fault("coefs.xml", two_cubes("0 0 0 1 0 0"), "Geometry 3: 6 coefficients, the basis needs 3 x 8");
  expect_fault("nan.xml", two_cubes("0 0 0 1 0 x 0 1 0 1 1 0 0 0 1 1 0 1 0 1 1 1 1 1"), "'x' is not a number");
  const std::string cube = "0 0 0 1 0 0 0 1 0 1 1 0 0 0 1 1 0 1 0 1 1 1 1 1";
  // The scanner keeps the first text run only: numbers after a comment must not be lost silently.
  expect_fault("comment.xml", two_cubes("0 0 0 1 0 0 0 1 0 1 1 0 <!-- c --> 0 0 1 1 0 1 0 1 1 1 1 1"),
               "Geometry 3: coefs: markup inside the numbers");
  expect_fault("interface_id.xml", two_cubes(cube, "3 2 7 1 0 1 2 0 1 1"), "interface 1 names patch id 7");
  expect_fault("interface_short.xml", two_cubes(cube, "3 2 4 1 0 1 2"), "groups of 10");
  expect_fault("interface_side.xml", two_cubes(cube, "3 9 4 1 0 1 2 0 1 1"), "side 9 is not 1..6");
  expect_fault("interface_map.xml", two_cubes(cube, "3 2 4 1 0 0 2 0 1 1"), "not a permutation");
  std::string knots = good;
  const std::string ordered = "index=\"1\"><KnotVector degree=\"1\">0 0 1 1";
  knots.replace(knots.find(ordered), ordered.size(), "index=\"1\"><KnotVector degree=\"1\">0 1 0 1");
  expect_fault("knots.xml", knots, "Geometry 3 direction 1: B-spline basis: knots are not non-decreasing");
  std::string no_mp = good.substr(0, good.find(" <MultiPatch")) + "</xml>\n";
  expect_fault("no_multipatch.xml", no_mp, "expected one <MultiPatch>, found 0");
  expect_fault("missing.xml", "", "not well-formed XML");
}
