// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/examples/shapes.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "ballmap/core/error.h"

namespace ballmap {

namespace {

using Eigen::Vector3d;

// Every shape below is a union of convex sets that all contain the origin, smoothed where they
// meet: such a union is star-shaped about the origin, hence a topological ball (connected, genus 0).

// Distance-like function of the ellipsoid with semi-axes `axes` centred at the origin: exact on the
// surface, |gradient| between min(axes)/max(axes) and 1 near it.
double ellipsoid(const Vector3d& p, const Vector3d& axes) {
  return (p.cwiseQuotient(axes).norm() - 1) * axes.minCoeff();
}

// Signed distance to a "round cone": the convex hull of a sphere of radius r0 at the origin and one
// of radius r1 < r0 at `tip` (Quilez). In the plane of the axis, with y along the axis and x the
// distance from it, the side is the line at angle asin((r0 - r1)/length) from the axis.
double round_cone(const Vector3d& p, const Vector3d& tip, double r0, double r1) {
  const double length = tip.norm();
  const Vector3d axis = tip / length;
  const double y = p.dot(axis);
  const double x = (p - y * axis).norm();
  const double b = (r0 - r1) / length;  // sine of the side's slope
  const double a = std::sqrt(1 - b * b);
  const double k = -b * x + a * y;      // position along the side
  if (k < 0) return std::hypot(x, y) - r0;
  if (k > a * length) return std::hypot(x, y - length) - r1;
  return a * x + b * y - r0;
}

// Cubic smooth minimum (Quilez): equals min(d1, d2) where they differ by more than k, C² blend
// within; lowers the minimum by up to k/6, which fills the crease where two solids meet.
double smooth_min(double d1, double d2, double k) {
  const double h = std::max(k - std::abs(d1 - d2), 0.0) / k;
  return std::min(d1, d2) - h * h * h * k / 6;
}

// The unit ball: its exact analytic volume 4π/3 is what tests and the pipeline compare against.
ImplicitShape ball() { return {[](const Vector3d& p) { return p.norm() - 1; }, Vector3d::Zero(), 1.0}; }

// An ellipsoid with semi-axes 1.5, 1, 0.6: volume 4π/3·0.9 = 1.2π, three unequal directions.
ImplicitShape ellipsoid_shape() {
  const Vector3d axes(1.5, 1.0, 0.6);
  return {[axes](const Vector3d& p) { return ellipsoid(p, axes); }, Vector3d::Zero(), 1.5};
}

// Two balls of radius 0.8 centred at x = ±0.7, smoothly joined: a waist of radius about 0.57 between
// lobes of radius 0.8, the mildly non-convex case.
ImplicitShape peanut() {
  auto f = [](const Vector3d& p) {
    const double left = (p - Vector3d(-0.7, 0, 0)).norm() - 0.8;
    const double right = (p - Vector3d(0.7, 0, 0)).norm() - 0.8;
    return smooth_min(left, right, 0.6);
  };
  return {f, Vector3d::Zero(), 1.5};
}

// A flattened body (semi-axes 0.55, 0.55, 0.3) with five tapered arms in its plane, each reaching
// 1.4 from the centre with radius 0.28 at the root and 0.09 at the tip: thin, long parts, where
// harmonic maps to the ball compress most.
ImplicitShape starfish() {
  constexpr int kArms = 5;
  std::array<Vector3d, kArms> tips;
  for (int i = 0; i < kArms; ++i) {
    const double angle = 2 * std::numbers::pi * i / kArms;
    tips[i] = 1.4 * Vector3d(std::cos(angle), std::sin(angle), 0);
  }
  auto f = [tips](const Vector3d& p) {
    double d = ellipsoid(p, Vector3d(0.55, 0.55, 0.3));
    for (const Vector3d& tip : tips) d = smooth_min(d, round_cone(p, tip, 0.28, 0.09), 0.15);
    return d;
  };
  return {f, Vector3d::Zero(), 1.5};
}

struct Example {
  const char* name;
  ImplicitShape (*shape)();
  double default_size;  // mean edge length giving about 1k–5k vertices
};

constexpr std::array<Example, 4> kExamples{{
    {"ball", ball, 0.15},
    {"ellipsoid", ellipsoid_shape, 0.14},
    {"peanut", peanut, 0.14},
    {"starfish", starfish, 0.08},
}};

const Example& find_example(const std::string& name) {
  for (const Example& e : kExamples)
    if (name == e.name) return e;
  std::string valid;
  for (const Example& e : kExamples) valid += std::string(valid.empty() ? "" : ", ") + e.name;
  throw InputError("", "unknown example shape '" + name + "' (valid: " + valid + ")");
}

}  // namespace

std::vector<std::string> example_names() {
  std::vector<std::string> names;
  for (const Example& e : kExamples) names.emplace_back(e.name);
  return names;
}

ImplicitShape example_shape(const std::string& name) { return find_example(name).shape(); }

TetMesh make_example(const std::string& name, double size) {
  const Example& example = find_example(name);
  ImplicitMeshingOptions options;
  options.size = size == 0 ? example.default_size : size;
  return mesh_implicit(example.shape(), options);
}

}  // namespace ballmap
