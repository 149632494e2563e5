// SPDX-License-Identifier: GPL-3.0-or-later
// The stress shapes with thin parts (arms4 … arms32, tool, hand) at their default sizes: valid balls of
// the expected size and volume whose thin parts are as long and as thick as stated; the graded mesher.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "ballmap/core/boundary.h"
#include "ballmap/core/check.h"
#include "ballmap/core/error.h"
#include "ballmap/core/geometry.h"
#include "ballmap/examples/shapes.h"
#include "ballmap/io/implicit_mesher.h"

using namespace ballmap;
using Eigen::Vector3d;

namespace {

constexpr double kPi = std::numbers::pi;

const std::vector<std::string> kStressShapes = {"arms4", "arms8", "arms16", "arms32", "tool", "hand"};

Vector3d vertex(const TetMesh& m, int v) { return m.V.row(v).transpose(); }

// Mean edge length of the tets whose centroid satisfies `where`; NaN if there is none.
template <typename Where>
double mean_edge_where(const TetMesh& m, Where where) {
  double sum = 0;
  int edges = 0;
  for (int t = 0; t < m.num_tets(); ++t) {
    Vector3d c = Vector3d::Zero();
    for (int i = 0; i < 4; ++i) c += vertex(m, m.T(t, i)) / 4;
    if (!where(c)) continue;
    for (const auto& e : kTetEdges) sum += (vertex(m, m.T(t, e[0])) - vertex(m, m.T(t, e[1]))).norm();
    edges += 6;
  }
  return edges ? sum / edges : std::numeric_limits<double>::quiet_NaN();
}

// A point's coordinates along a thin part's axis (from its root) and its distance from the axis.
struct AxisCoordinates {
  double along, off;
};
AxisCoordinates axis_coordinates(const ThinPart& part, const Vector3d& p) {
  const Vector3d u = (part.tip - part.root).normalized();
  const double along = (p - part.root).dot(u);
  return {along, (p - part.root - along * u).norm()};
}

// Volume of the capsule of radius r around [0, c] (|c| = length) outside the unit ball centred at 0
// (r < 1 < length): the cylinder over each point of the disk from the sphere to the end, plus the half ball.
double capsule_outside_unit_ball(double length, double r) {
  return kPi * r * r * length - 2 * kPi / 3 * (1 - std::pow(1 - r * r, 1.5)) + 2 * kPi / 3 * r * r * r;
}

// Volume of a box of half-extents `half` grown by a ball of radius r (Steiner's formula).
double rounded_box_volume(const Vector3d& half, double r) {
  const double a = half.x(), b = half.y(), c = half.z();
  return 8 * a * b * c + 8 * (a * b + b * c + c * a) * r + 2 * kPi * (a + b + c) * r * r + 4 * kPi / 3 * r * r * r;
}

// Volume of the convex hull of a ball of radius r0 at 0 and one of radius r1 < r0 at distance l, ahead
// of the plane through the first centre: the frustum between the circles where the cone touches the
// balls, the small ball's cap beyond it, less the big ball's cap beyond its circle.
double round_cone_front_volume(double r0, double r1, double l) {
  const double s = (r0 - r1) / l, c = std::sqrt(1 - s * s);
  const double y0 = r0 * s, y1 = l + r1 * s, rho0 = r0 * c, rho1 = r1 * c;
  auto cap = [](double radius, double height) { return kPi * height * height * (3 * radius - height) / 3; };
  const double frustum = kPi * (y1 - y0) * (rho0 * rho0 + rho0 * rho1 + rho1 * rho1) / 3;
  return 2 * kPi / 3 * r0 * r0 * r0 - cap(r0, r0 - y0) + frustum + cap(r1, r1 - r1 * s);
}

// The solids' volumes, where they have a closed form (the blends' fillets, a few 1e-4, left out):
// armsN: the unit ball and five capsules of radius 0.1 reaching 1 + 0.1·N; tool: the rounded box, the
// shaft outside it (from x = 0.05 to the taper at 1.34) and the taper (0.05 to 0.01 over 0.2).
std::map<std::string, double> closed_form_volumes() {
  std::map<std::string, double> v;
  for (int n : {4, 8, 16, 32})
    v["arms" + std::to_string(n)] = 4 * kPi / 3 + 5 * capsule_outside_unit_ball(1 + 0.1 * n - 0.1, 0.1);
  v["tool"] = rounded_box_volume(Vector3d(0.27, 0.07, 0.07), 0.08) + kPi * 0.05 * 0.05 * (1.34 - 0.05) +
              round_cone_front_volume(0.05, 0.01, 0.2);
  return v;
}

// The expected vertex counts at the default sizes (measured, with some room).
struct Expected {
  int min_vertices, max_vertices;
};
const std::map<std::string, Expected> kExpected = {
    {"arms4", {1200, 1800}},  {"arms8", {1400, 2300}}, {"arms16", {2200, 3300}},
    {"arms32", {3600, 5000}}, {"tool", {1400, 2100}},  {"hand", {1700, 2600}},
};

TEST(StressShapes, StatedAspectRatios) {
  for (int n : {4, 8, 16, 32}) {
    const std::vector<ThinPart> parts = example_thin_parts("arms" + std::to_string(n));
    ASSERT_EQ(parts.size(), 5u) << n;
    for (const ThinPart& p : parts) {
      EXPECT_NEAR(p.aspect_ratio(), n, 1e-9 * n) << n;
      EXPECT_NEAR(p.root.norm(), 1, 1e-12) << "arms start on the unit ball";
    }
  }
  const std::vector<ThinPart> tool = example_thin_parts("tool");
  ASSERT_EQ(tool.size(), 1u);
  EXPECT_NEAR(tool[0].aspect_ratio(), 30, 1e-9);
  const std::vector<ThinPart> hand = example_thin_parts("hand");
  ASSERT_EQ(hand.size(), 5u);
  double shortest = 1e9, longest = 0;
  for (const ThinPart& p : hand) {
    shortest = std::min(shortest, p.aspect_ratio());
    longest = std::max(longest, p.aspect_ratio());
  }
  EXPECT_GT(shortest, 5);  // the thumb
  EXPECT_LT(longest, 11);  // the middle finger
  for (const char* plain : {"ball", "ellipsoid", "peanut", "starfish"}) EXPECT_TRUE(example_thin_parts(plain).empty());
  EXPECT_THROW(example_thin_parts("octopus"), InputError);
}

class StressShape : public ::testing::TestWithParam<std::string> {};

// At the default size: a ball check_mesh accepts as it is, of the expected number of vertices, with the
// closed-form volume where there is one; every thin part is as long (root to tip along its axis) and as
// thick as stated, with edges shorter than its radius, and the body's edges are longer.
TEST_P(StressShape, DefaultMeshHasItsThinParts) {
  const std::string name = GetParam();
  TetMesh m = make_example(name);
  CheckResult result;
  ASSERT_NO_THROW(result = check_mesh(m, name)) << name;
  EXPECT_TRUE(result.warnings.empty()) << name;
  EXPECT_GE(m.num_vertices(), kExpected.at(name).min_vertices) << name;
  EXPECT_LE(m.num_vertices(), kExpected.at(name).max_vertices) << name;

  const std::map<std::string, double> volumes = closed_form_volumes();
  if (volumes.count(name)) {
    // Inscribed in the surface, the mesh loses ~0.17·(edge / radius)² of each thin part (polygons for
    // circles) and ~0.35·(edge / radius)² of the rounded body.
    const double exact = volumes.at(name), meshed = total_volume(m);
    EXPECT_LT(meshed, exact * 1.002) << name;
    EXPECT_GT(meshed, exact * 0.97) << name;
  }

  const std::vector<int> boundary = boundary_vertices(boundary_faces(m.T));
  const std::vector<ThinPart> parts = example_thin_parts(name);
  for (const ThinPart& part : parts) {
    const double length = (part.tip - part.root).norm(), r = part.radius;
    // The tip: the farthest vertex along the axis, near it. Mesh_3 need not put a vertex on the very tip,
    // but keeps the surface within a tenth of the edge length of it.
    double reach = -1;
    for (int v = 0; v < m.num_vertices(); ++v) {
      const AxisCoordinates a = axis_coordinates(part, vertex(m, v));
      if (a.off < 1.5 * r) reach = std::max(reach, a.along);
    }
    EXPECT_LT(reach, length + 1e-6) << name;
    EXPECT_GT(reach, length - 0.3 * r) << name;
    // The middle half of the part: its boundary vertices lie on the cylinder of radius r.
    double thinnest = 1e9, thickest = 0;
    for (int v : boundary) {
      const AxisCoordinates a = axis_coordinates(part, vertex(m, v));
      if (a.along < 0.25 * length || a.along > 0.75 * length || a.off > 1.5 * r) continue;
      thinnest = std::min(thinnest, a.off);
      thickest = std::max(thickest, a.off);
    }
    EXPECT_NEAR(thinnest, r, 1e-3 * r) << name;
    EXPECT_NEAR(thickest, r, 1e-3 * r) << name;
    EXPECT_NEAR(reach / thickest, part.aspect_ratio(), 0.3) << name;
    const double part_edge = mean_edge_where(m, [&](const Vector3d& c) {
      const AxisCoordinates a = axis_coordinates(part, c);
      return a.along > 0.25 * length && a.along < 0.75 * length && a.off < r;
    });
    EXPECT_LT(part_edge, r) << name;
  }
  const double body_edge = mean_edge_where(m, [&](const Vector3d& c) {
    for (const ThinPart& part : parts) {
      const AxisCoordinates a = axis_coordinates(part, c);
      const double length = (part.tip - part.root).norm();
      const double beyond = a.along < 0 ? -a.along : a.along > length ? a.along - length : 0;
      if (std::hypot(beyond, a.off) < 3 * part.radius) return false;
    }
    return true;
  });
  const double thin_edge = mean_edge_where(m, [&](const Vector3d& c) {
    for (const ThinPart& part : parts) {
      const AxisCoordinates a = axis_coordinates(part, c);
      if (a.along > 0 && a.along < (part.tip - part.root).norm() && a.off < part.radius) return true;
    }
    return false;
  });
  EXPECT_GT(body_edge, 1.5 * thin_edge) << name << ": the body is meshed coarser than the thin parts";
}

INSTANTIATE_TEST_SUITE_P(All, StressShape, ::testing::ValuesIn(kStressShapes),
                         [](const auto& info) { return info.param; });

// A size field grading from 0.1 at x = -1 to 0.25 at x = 1 on the unit ball: the edges follow it.
TEST(ImplicitMesher, SizeFieldGradesTheMesh) {
  ImplicitMeshingOptions o;
  o.size_field = [](const Vector3d& x) { return 0.175 + 0.075 * x.x(); };
  const TetMesh m = mesh_implicit(example_shape("ball"), o);
  const double left = mean_edge_where(m, [](const Vector3d& c) { return c.x() < -0.5; });
  const double right = mean_edge_where(m, [](const Vector3d& c) { return c.x() > 0.5; });
  EXPECT_NEAR(left, 0.175 - 0.075 * 0.75, 0.2 * 0.12);
  EXPECT_NEAR(right, 0.175 + 0.075 * 0.75, 0.2 * 0.23);
}

TEST(ImplicitMesher, SizeFieldMustBePositive) {
  ImplicitMeshingOptions o;
  o.size = -1;  // not used with a field
  o.size_field = [](const Vector3d& x) { return x.x() > 0.5 ? 0.0 : 0.2; };
  EXPECT_THROW(mesh_implicit(example_shape("ball"), o), std::invalid_argument);
  o.size_field = [](const Vector3d&) { return 0.2; };
  EXPECT_NO_THROW(mesh_implicit(example_shape("ball"), o));
}

}  // namespace
