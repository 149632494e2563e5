// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/examples/shapes.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <stdexcept>

#include <Eigen/Geometry>

#include "ballmap/core/error.h"

namespace ballmap {

namespace {

using Eigen::Vector3d;

// Every shape below but "hand" is a union of convex sets that all contain the origin, smoothed where
// they meet: such a union is star-shaped about the origin, hence a topological ball (connected, genus 0).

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

// Signed distance to the capsule of `radius` around the segment [a, b].
double capsule(const Vector3d& p, const Vector3d& a, const Vector3d& b, double radius) {
  const Vector3d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (p - a - t * ab).norm() - radius;
}

// Signed distance to the box of half-extents `half` + `rounding` centred at the origin, its edges and
// corners rounded with radius `rounding` (Quilez).
double rounded_box(const Vector3d& p, const Vector3d& half, double rounding) {
  const Vector3d q = p.cwiseAbs() - half;
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0) - rounding;
}

// The distance along the ray from `start` (inside) in direction `dir` (unit) at which f becomes
// positive, by bisection between 0 and `far` (outside).
double exit_distance(const std::function<double(const Vector3d&)>& f, const Vector3d& start, const Vector3d& dir,
                     double far) {
  double in = 0, out = far;
  for (int i = 0; i < 60; ++i) {
    const double mid = (in + out) / 2;
    (f(start + mid * dir) < 0 ? in : out) = mid;
  }
  return in;
}

// A stress shape: a body with thin parts ("limbs"), each a convex solid reaching out of the body, blended
// into it by a smooth minimum of width `blend`. `parts` are the limbs' axes and radii (ThinPart).
struct Limbed {
  std::function<double(const Vector3d&)> body;
  std::vector<std::function<double(const Vector3d&)>> limbs;
  std::vector<ThinPart> parts;
  double blend;
  double bounding_radius;
  double body_size_ratio;  // edge length in the body over that in the thinnest part
};

// Every stress shape is defined along its own axes, then turned by this fixed rotation, so that no
// thin part runs along a coordinate axis (a grid estimate of its volume would alias along it).
Eigen::Matrix3d stress_rotation() { return Eigen::AngleAxisd(0.6, Vector3d(1, 2, 3).normalized()).toRotationMatrix(); }

ImplicitShape limbed_shape(const Limbed& l) {
  const Eigen::Matrix3d to_local = stress_rotation().transpose();
  auto f = [l, to_local](const Vector3d& x) {
    const Vector3d p = to_local * x;
    double limbs = std::numeric_limits<double>::infinity();
    for (const auto& limb : l.limbs) limbs = std::min(limbs, limb(p));
    return smooth_min(l.body(p), limbs, l.blend);
  };
  return {f, Vector3d::Zero(), l.bounding_radius};
}

std::vector<ThinPart> limbed_parts(const Limbed& l) {
  const Eigen::Matrix3d rotation = stress_rotation();
  std::vector<ThinPart> parts = l.parts;
  for (ThinPart& part : parts) {
    part.root = rotation * part.root;
    part.tip = rotation * part.tip;
  }
  return parts;
}

// The relative edge length at x: the part's radius over the thinnest one's inside a thin part, growing by
// half the distance from it in units of the thinnest radius, at most body_size_ratio. Lipschitz with
// constant 1/(2·thinnest radius), so size times it varies by size/(2·radius) per unit length.
std::function<double(const Vector3d&)> limbed_relative_size(const Limbed& l) {
  const std::vector<ThinPart> parts = limbed_parts(l);
  double thinnest = std::numeric_limits<double>::infinity();
  for (const ThinPart& part : parts) thinnest = std::min(thinnest, part.radius);
  const double cap = l.body_size_ratio;
  return [parts, thinnest, cap](const Vector3d& x) {
    double rel = cap;
    for (const ThinPart& part : parts) {
      const Vector3d axis = part.tip - part.root;
      const double t = std::clamp((x - part.root).dot(axis) / axis.squaredNorm(), 0.0, 1.0);
      const double outside = std::max((x - part.root - t * axis).norm() - part.radius, 0.0);
      rel = std::min(rel, (part.radius + 0.5 * outside) / thinnest);
    }
    return rel;
  };
}

// armsN: a ball of radius 1 with five arms of radius 0.1 along the directions of a triangular bipyramid
// (the two poles and three directions 120° apart on the equator), each reaching N radii beyond the
// ball: a capsule from the centre to 1 + (N - 1)·0.1 (its tip at 1 + N·0.1). The body's radius is ten
// arm radii. Ball and capsules are convex and contain the centre, so the solid is star-shaped.
Limbed arms(int aspect) {
  constexpr double kBody = 1, kRadius = 0.1;
  const double s = std::sqrt(3.0) / 2;
  const std::array<Vector3d, 5> dirs{Vector3d(0, 0, 1), Vector3d(0, 0, -1), Vector3d(1, 0, 0), Vector3d(-0.5, s, 0),
                                     Vector3d(-0.5, -s, 0)};
  Limbed l;
  l.body = [](const Vector3d& p) { return p.norm() - kBody; };
  for (const Vector3d& d : dirs) {
    const Vector3d tip = (kBody + aspect * kRadius) * d;
    const Vector3d end = tip - kRadius * d;
    l.limbs.push_back([end](const Vector3d& p) { return capsule(p, Vector3d::Zero(), end, kRadius); });
    l.parts.push_back({kBody * d, tip, kRadius});
  }
  l.blend = 0.05;
  l.bounding_radius = kBody + aspect * kRadius;
  l.body_size_ratio = 3;
  return l;
}

// tool: a screwdriver. A box-like handle (0.7 by 0.3 by 0.3, edges rounded with radius 0.08, from
// x = -0.65 to 0.05 along its axis x) and a shaft of radius 0.05 from inside the handle to x = 1.55,
// 30 shaft radii beyond the handle, its last 0.2 tapering to a rounded point of radius 0.01.
// Shaft and point together are the convex hull of three balls on the axis (radii 0.05, 0.05, 0.01);
// it and the handle are convex and contain the origin, so the solid is star-shaped.
Limbed tool() {
  constexpr double kShaft = 0.05, kPoint = 0.01, kTaper = 0.2, kRoot = 0.05;
  const Vector3d axis = Vector3d::UnitX();
  const Vector3d root = kRoot * axis, tip = root + 30 * kShaft * axis;
  const Vector3d taper_end = tip - kPoint * axis, taper_start = taper_end - kTaper * axis;
  Limbed l;
  l.body = [](const Vector3d& p) { return rounded_box(p - Vector3d(-0.3, 0, 0), Vector3d(0.27, 0.07, 0.07), 0.08); };
  l.limbs.push_back([=](const Vector3d& p) {
    return std::min(capsule(p, Vector3d::Zero(), taper_start, kShaft),
                    round_cone(p - taper_start, taper_end - taper_start, kShaft, kPoint));
  });
  l.parts.push_back({root, tip, kShaft});
  l.blend = 0.03;
  l.bounding_radius = 1.6;
  l.body_size_ratio = 2;
  return l;
}

// hand: a flat palm (a box rounded with radius 0.07, 0.9 wide, 0.9 high, 0.26 thick) with four fingers
// out of its top edge, slightly splayed, and a thumb out of its side towards the front; the fingers
// (little to index) have radii 0.062–0.072 and reach 0.5–0.75 beyond the palm, the thumb 0.085 and
// 0.45 (aspect ratios 5.3–10.4). Each finger is a capsule from inside the palm; outside the palm no
// two meet, so the solid is a ball with five balls glued to it along disks: a ball.
Limbed hand() {
  struct Finger {
    Vector3d start, dir;
    double radius, length;
  };
  const std::array<Finger, 5> fingers{{
      {Vector3d(-0.33, 0.2, 0), Vector3d(-0.1, 1, 0), 0.062, 0.5},   // little
      {Vector3d(-0.11, 0.2, 0), Vector3d(-0.03, 1, 0), 0.068, 0.68}, // ring
      {Vector3d(0.11, 0.2, 0), Vector3d(0.03, 1, 0), 0.072, 0.75},   // middle
      {Vector3d(0.33, 0.2, 0), Vector3d(0.1, 1, 0), 0.07, 0.68},     // index
      {Vector3d(0.25, -0.15, 0), Vector3d(1, 0.5, 0.35), 0.085, 0.45}, // thumb
  }};
  Limbed l;
  l.body = [](const Vector3d& p) { return rounded_box(p, Vector3d(0.38, 0.38, 0.06), 0.07); };
  for (const Finger& f : fingers) {
    const Vector3d dir = f.dir.normalized();
    const Vector3d root = f.start + exit_distance(l.body, f.start, dir, 2) * dir;
    const Vector3d tip = root + f.length * dir;
    const Vector3d start = f.start, end = tip - f.radius * dir;
    const double radius = f.radius;
    l.limbs.push_back([start, end, radius](const Vector3d& p) { return capsule(p, start, end, radius); });
    l.parts.push_back({root, tip, f.radius});
  }
  l.blend = 0.04;
  l.bounding_radius = 1.4;
  l.body_size_ratio = 2;
  return l;
}

struct Example {
  const char* name;
  ImplicitShape (*shape)();  // a plain shape, meshed with a uniform size; or
  Limbed (*limbed)();        // a stress shape, meshed with a graded size
  double default_size;       // mean edge length (in the thinnest part) giving about 1k–5k vertices
};

Limbed arms4() { return arms(4); }
Limbed arms8() { return arms(8); }
Limbed arms16() { return arms(16); }
Limbed arms32() { return arms(32); }

constexpr std::array<Example, 10> kExamples{{
    {"ball", ball, nullptr, 0.15},
    {"ellipsoid", ellipsoid_shape, nullptr, 0.14},
    {"peanut", peanut, nullptr, 0.14},
    {"starfish", starfish, nullptr, 0.08},
    {"arms4", nullptr, arms4, 0.08},
    {"arms8", nullptr, arms8, 0.08},
    {"arms16", nullptr, arms16, 0.08},
    {"arms32", nullptr, arms32, 0.08},
    {"tool", nullptr, tool, 0.03},
    {"hand", nullptr, hand, 0.045},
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

ImplicitShape example_shape(const std::string& name) {
  const Example& e = find_example(name);
  return e.shape ? e.shape() : limbed_shape(e.limbed());
}

std::vector<ThinPart> example_thin_parts(const std::string& name) {
  const Example& e = find_example(name);
  return e.limbed ? limbed_parts(e.limbed()) : std::vector<ThinPart>{};
}

TetMesh make_example(const std::string& name, double size) {
  const Example& example = find_example(name);
  ImplicitMeshingOptions options;
  options.size = size == 0 ? example.default_size : size;
  if (!example.limbed) return mesh_implicit(example.shape(), options);
  const Limbed limbed = example.limbed();
  if (!(options.size > 0)) throw std::invalid_argument("make_example: size must be positive");
  options.size_field = [relative = limbed_relative_size(limbed), h = options.size](const Vector3d& x) {
    return h * relative(x);
  };
  return mesh_implicit(limbed_shape(limbed), options);
}

}  // namespace ballmap
