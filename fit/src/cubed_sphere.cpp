// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/fit/cubed_sphere.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include <Eigen/LU>

#include "ballmap/core/union_find.h"
#include "ballmap/fit/gauss_legendre.h"
#include "ballmap/fit/interpolate.h"

namespace ballmap {

namespace {

void check_resolution(int degree, int elements) {
  if (degree < 1 || elements < 1)
    throw std::invalid_argument("ball layout: degree " + std::to_string(degree) + " and " + std::to_string(elements) +
                                " elements per direction (both must be >= 1)");
}

// Interpolation gives coincident side control points of neighbouring patches that differ in the
// last bits; make each cluster (points within tol of each other) equal to its first member, so
// the interfaces share control points bit for bit.
void unify_side_control_points(std::vector<TensorVolume>& patches, double tol) {
  struct Ref {
    int patch, row;
  };
  std::vector<Ref> refs;
  for (int p = 0; p < static_cast<int>(patches.size()); ++p) {
    const TensorVolume& V = patches[p];
    for (int s = 1; s <= 6; ++s) {
      const Side side = static_cast<Side>(s);
      const int d = side_direction(side);
      const int na = V.count(d == 0 ? 1 : 0), nb = V.count(d == 2 ? 1 : 2);
      for (int b = 0; b < nb; ++b)
        for (int a = 0; a < na; ++a) refs.push_back({p, side_control_index(V, side, a, b)});
    }
  }
  const auto pos = [&](const Ref& r) -> Eigen::Vector3d { return patches[r.patch].control.row(r.row).transpose(); };
  std::vector<int> order(refs.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::sort(order.begin(), order.end(), [&](int i, int j) { return pos(refs[i])(0) < pos(refs[j])(0); });
  UnionFind sets(static_cast<int>(refs.size()));
  for (size_t i = 0; i < order.size(); ++i)
    for (size_t j = i + 1; j < order.size() && pos(refs[order[j]])(0) - pos(refs[order[i]])(0) <= tol; ++j)
      if ((pos(refs[order[i]]) - pos(refs[order[j]])).norm() <= tol) sets.unite(order[i], order[j]);
  std::vector<int> first(refs.size(), -1);  // per set root: its lowest reference
  for (int i = 0; i < static_cast<int>(refs.size()); ++i)
    if (first[sets.find(i)] < 0) first[sets.find(i)] = i;
  for (int i = 0; i < static_cast<int>(refs.size()); ++i) {
    const Ref& r = refs[first[sets.find(i)]];
    patches[refs[i].patch].control.row(refs[i].row) = patches[r.patch].control.row(r.row);
  }
}

std::array<BSplineBasis, 3> uniform_bases(int degree, int elements) {
  const BSplineBasis b = BSplineBasis::uniform(degree, elements);
  return {b, b, b};
}

}  // namespace

Eigen::Vector3d cubed_sphere_map(int patch, const Eigen::Vector3d& uvw, double a) {
  if (patch < 0 || patch >= kCubedSpherePatches)
    throw std::invalid_argument("cubed sphere: patch " + std::to_string(patch) + " (there are 7)");
  if (!(a > 0 && a < 1 / std::sqrt(3.0)))
    throw std::invalid_argument("cubed sphere: inner cube half-width " + std::to_string(a) + " not in (0, 1/sqrt(3))");
  if (patch == 0) return a * (2 * uvw.array() - 1).matrix();
  const int k = (patch - 1) / 2;
  const double sigma = (patch - 1) % 2 == 0 ? 1 : -1;
  const int t1 = sigma > 0 ? (k + 1) % 3 : (k + 2) % 3, t2 = sigma > 0 ? (k + 2) % 3 : (k + 1) % 3;
  Eigen::Vector3d C, q;
  C(k) = sigma * a;
  C(t1) = a * (2 * uvw(0) - 1);
  C(t2) = a * (2 * uvw(1) - 1);
  const double quarter = std::numbers::pi / 4;
  q(k) = sigma;
  q(t1) = std::tan(quarter * (2 * uvw(0) - 1));
  q(t2) = std::tan(quarter * (2 * uvw(1) - 1));
  return (1 - uvw(2)) * C + uvw(2) * q.normalized();
}

Multipatch cubed_sphere_ball(int degree, int elements, double a) {
  check_resolution(degree, elements);
  return cubed_sphere_ball(degree, CubedSphereKnots::uniform(elements), a);
}

CubedSphereKnots CubedSphereKnots::uniform(int elements) {
  CubedSphereKnots k;
  std::vector<double> t(elements + 1);
  for (int e = 0; e <= elements; ++e) t[e] = static_cast<double>(e) / elements;
  k.axes = {t, t, t};
  k.radial = t;
  return k;
}

int CubedSphereKnots::intervals() const {
  size_t n = radial.size();
  for (const std::vector<double>& t : axes) n = std::max(n, t.size());
  return static_cast<int>(n) - 1;
}

int cubed_sphere_axis(int patch, int d) {
  if (patch < 0 || patch >= kCubedSpherePatches || d < 0 || d > 2)
    throw std::invalid_argument("cubed sphere: no direction " + std::to_string(d) + " of patch " + std::to_string(patch));
  if (patch == 0) return d;
  if (d == 2) return -1;
  const int k = (patch - 1) / 2;
  const bool positive = (patch - 1) % 2 == 0;  // as cubed_sphere_map's t1, t2
  return (k + 1 + (positive == (d == 0) ? 0 : 1)) % 3;
}

Multipatch cubed_sphere_ball(int degree, const CubedSphereKnots& knots, double a) {
  const auto basis = [&](const std::vector<double>& t) {
    bool increasing = t.size() >= 2 && t.front() == 0 && t.back() == 1;
    for (size_t i = 1; i < t.size(); ++i) increasing = increasing && t[i] > t[i - 1];
    if (!increasing) throw std::invalid_argument("ball layout: knot lines must increase strictly from 0 to 1");
    std::vector<double> U(degree + 1, 0.0);
    U.insert(U.end(), t.begin() + 1, t.end() - 1);
    U.insert(U.end(), degree + 1, 1.0);
    return BSplineBasis(degree, std::move(U));
  };
  check_resolution(degree, 1);
  std::vector<TensorVolume> patches;
  for (int p = 0; p < kCubedSpherePatches; ++p) {
    std::array<BSplineBasis, 3> bases{basis(knots.radial), basis(knots.radial), basis(knots.radial)};
    for (int d = 0; d < 3; ++d)
      if (const int axis = cubed_sphere_axis(p, d); axis >= 0) bases[d] = basis(knots.axes[axis]);
    patches.push_back(interpolate(bases, [&](const Eigen::Vector3d& x) { return cubed_sphere_map(p, x, a); }));
  }
  // Interpolation errors are far below the spacing of control points; round-off is ~1e-16.
  unify_side_control_points(patches, 1e-10);
  return build_multipatch(std::move(patches));
}

Eigen::Vector3d single_patch_ball_map(const Eigen::Vector3d& uvw) {
  const Eigen::Array3d X = 2 * uvw.array() - 1, X2 = X * X;
  Eigen::Vector3d x;
  for (int d = 0; d < 3; ++d) {
    const double b = X2((d + 1) % 3), c = X2((d + 2) % 3);
    x(d) = X(d) * std::sqrt(1 - b / 2 - c / 2 + b * c / 3);
  }
  return x;
}

Multipatch single_patch_ball(int degree, int elements) {
  check_resolution(degree, elements);
  return build_multipatch({interpolate(uniform_bases(degree, elements), single_patch_ball_map)});
}

double edge_jacobian_ratio(const TensorVolume& V, int samples) {
  double volume = 0;
  const int n = (3 * std::max({V.bases[0].degree(), V.bases[1].degree(), V.bases[2].degree()})) / 2 + 1;
  for_each_gauss_point(V, n, [&](const Eigen::Vector3d& uvw, double w) { volume += w * V.jacobian(uvw).determinant(); });
  double parameter_volume = 1;
  for (const BSplineBasis& b : V.bases) parameter_volume *= b.hi() - b.lo();
  double worst = 0;
  for (int d = 0; d < 3; ++d)  // edges along direction d
    for (int corner = 0; corner < 4; ++corner)
      for (int s = 0; s < samples; ++s) {
        Eigen::Vector3d uvw;
        const BSplineBasis& b = V.bases[d];
        uvw(d) = b.lo() + (b.hi() - b.lo()) * (s + 0.5) / samples;
        for (int e = 0; e < 2; ++e) {
          const BSplineBasis& c = V.bases[(d + 1 + e) % 3];
          uvw((d + 1 + e) % 3) = (corner >> e) & 1 ? c.hi() : c.lo();
        }
        worst = std::max(worst, std::abs(V.jacobian(uvw).determinant()));
      }
  return worst / (volume / parameter_volume);
}

}  // namespace ballmap
