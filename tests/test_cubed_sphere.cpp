// SPDX-License-Identifier: GPL-3.0-or-later
// Ball layouts: the seven-patch cubed sphere (18 interfaces with bit-identical control points,
// the sphere as boundary, approximation order p+1, det J > 0, volume -> 4π/3) and the single
// patch with its edge singularity.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/LU>

#include "ballmap/fit/cubed_sphere.h"
#include "ballmap/fit/jacobian_stats.h"

using namespace ballmap;

namespace {

const double kBallVolume = 4 * std::numbers::pi / 3;

// The control point of interface f's second patch that corresponds to control point (i,j,k) on
// f's first side.
int partner_index(const Multipatch& mp, const Interface& f, const std::array<int, 3>& ijk) {
  const TensorVolume& B = mp.patches[f.second.patch];
  std::array<int, 3> q;
  for (int d = 0; d < 3; ++d) {
    const int e = f.direction_map[d], n = B.count(e);
    q[e] = f.same_orientation[d] ? ijk[d] : n - 1 - ijk[d];
  }
  const int nb = side_direction(f.second.side);
  q[nb] = side_at_end(f.second.side) ? B.count(nb) - 1 : 0;
  return B.index(q[0], q[1], q[2]);
}

// Max | |x| - 1 | over an s×s sample of every boundary side, and over the boundary control points.
void sphere_errors(const Multipatch& mp, int s, double& surface, double& control) {
  surface = control = 0;
  for (const PatchSide& b : mp.boundary) {
    const TensorVolume& V = mp.patches[b.patch];
    const int d = side_direction(b.side), t1 = d == 0 ? 1 : 0, t2 = d == 2 ? 1 : 2;
    for (int j = 0; j <= s; ++j)
      for (int i = 0; i <= s; ++i) {
        Eigen::Vector3d uvw;
        uvw(d) = side_at_end(b.side) ? 1 : 0;
        uvw(t1) = double(i) / s;
        uvw(t2) = double(j) / s;
        surface = std::max(surface, std::abs(V.point(uvw).norm() - 1));
      }
    for (int j = 0; j < V.count(t2); ++j)
      for (int i = 0; i < V.count(t1); ++i)
        control = std::max(control, std::abs(V.control.row(side_control_index(V, b.side, i, j)).norm() - 1));
  }
}

// Max |x_spline - x_exact| over a samples³ grid of each patch, off the Greville points.
double map_error(const Multipatch& mp, int samples) {
  double e = 0;
  for (int p = 0; p < kCubedSpherePatches; ++p)
    for (int k = 0; k < samples; ++k)
      for (int j = 0; j < samples; ++j)
        for (int i = 0; i < samples; ++i) {
          const Eigen::Vector3d uvw((i + 0.382) / samples, (j + 0.618) / samples, (k + 0.5) / samples);
          e = std::max(e, (mp.patches[p].point(uvw) - cubed_sphere_map(p, uvw)).norm());
        }
  return e;
}

}  // namespace

TEST(CubedSphere, ExactMapIsContinuousAndOnTheSphere) {
  // Shell sides at w = 1 lie on the sphere, at w = 0 on the inner cube's faces.
  for (int p = 1; p < kCubedSpherePatches; ++p)
    for (double u : {0.0, 0.3, 1.0})
      for (double v : {0.0, 0.7, 1.0}) {
        EXPECT_NEAR(cubed_sphere_map(p, {u, v, 1}).norm(), 1, 1e-15);
        EXPECT_NEAR(cubed_sphere_map(p, {u, v, 0}).lpNorm<Eigen::Infinity>(), 0.5, 1e-15);
      }
  EXPECT_THROW(cubed_sphere_map(7, {0, 0, 0}), std::invalid_argument);
  EXPECT_THROW(cubed_sphere_map(1, {0, 0, 0}, 0.6), std::invalid_argument);
}

// The seven patches meet in 18 interfaces whose control points coincide bit for bit, the shells'
// back sides are the boundary.
void expect_conforming(const Multipatch& mp) {
  ASSERT_EQ(mp.patches.size(), 7u);
  ASSERT_EQ(mp.interfaces.size(), 18u);
  int cube_interfaces = 0;
  for (const Interface& f : mp.interfaces) {
    cube_interfaces += f.first.patch == 0;
    // Shells meet the cube with their front (w = 0) side.
    if (f.first.patch == 0) {
      EXPECT_EQ(f.second.side, Side::front);
    }
    const TensorVolume& A = mp.patches[f.first.patch];
    const int nd = side_direction(f.first.side);
    std::array<int, 3> ijk;
    ijk[nd] = side_at_end(f.first.side) ? A.count(nd) - 1 : 0;
    const int t1 = nd == 0 ? 1 : 0, t2 = nd == 2 ? 1 : 2;
    for (ijk[t2] = 0; ijk[t2] < A.count(t2); ++ijk[t2])
      for (ijk[t1] = 0; ijk[t1] < A.count(t1); ++ijk[t1]) {
        const Eigen::RowVector3d x = A.control.row(A.index(ijk[0], ijk[1], ijk[2]));
        const Eigen::RowVector3d y = mp.patches[f.second.patch].control.row(partner_index(mp, f, ijk));
        ASSERT_TRUE(x == y) << "interface " << f.first.patch << "/" << f.second.patch << ": " << x << " vs " << y;
      }
  }
  EXPECT_EQ(cube_interfaces, 6);
  ASSERT_EQ(mp.boundary.size(), 6u);
  for (int s = 0; s < 6; ++s) EXPECT_EQ(mp.boundary[s], (PatchSide{s + 1, Side::back}));
}

TEST(CubedSphere, EighteenInterfacesWithIdenticalControlPoints) {
  for (int p : {1, 2, 3})
    for (int n : {1, 3, 4}) {
      SCOPED_TRACE("p=" + std::to_string(p) + " n=" + std::to_string(n));
      expect_conforming(cubed_sphere_ball(p, n));
    }
}

TEST(CubedSphere, GradedKnotLinesStayConforming) {
  // Different breakpoints on each axis and radially: every interface still matches.
  CubedSphereKnots k;
  k.axes = {std::vector<double>{0, 0.2, 0.25, 0.3, 1}, std::vector<double>{0, 0.5, 0.9, 1},
            std::vector<double>{0, 0.1, 0.6, 0.7, 0.75, 1}};
  k.radial = {0, 0.5, 0.8, 1};
  EXPECT_EQ(k.intervals(), 5);
  const Multipatch mp = cubed_sphere_ball(3, k);
  expect_conforming(mp);
  for (int patch = 0; patch < kCubedSpherePatches; ++patch)
    for (int d = 0; d < 3; ++d) {
      const int axis = cubed_sphere_axis(patch, d);
      EXPECT_EQ(mp.patches[patch].bases[d].breakpoints(), axis < 0 ? k.radial : k.axes[axis]);
    }
  // The shells' directions run along the axes cubed_sphere_axis names: along it x_axis increases.
  for (int patch = 1; patch < kCubedSpherePatches; ++patch)
    for (int d = 0; d < 2; ++d) {
      const int axis = cubed_sphere_axis(patch, d);
      Eigen::Vector3d lo(0.5, 0.5, 0.3), hi = lo;
      lo(d) = 0.4, hi(d) = 0.6;
      EXPECT_GT(cubed_sphere_map(patch, hi)(axis), cubed_sphere_map(patch, lo)(axis)) << patch << " " << d;
    }
  // The uniform lists give the uniform layout bit for bit.
  const Multipatch a = cubed_sphere_ball(2, CubedSphereKnots::uniform(3)), b = cubed_sphere_ball(2, 3);
  for (int patch = 0; patch < kCubedSpherePatches; ++patch) EXPECT_TRUE(a.patches[patch].control == b.patches[patch].control);
}

TEST(CubedSphere, SphereApproximationConvergesAtOrderPPlusOne) {
  // Max errors on the sphere and of the whole map fall like h^{p+1}: the rate measured from 8
  // to 32 elements is clearly above p (it is still pre-asymptotic: ~p+1 - 0.1 for p = 2,
  // p+1 - 0.35 for p = 3, 4); control points are off the sphere by O(h²).
  for (int p : {2, 3, 4}) {
    std::vector<double> surface_errors, map_errors;
    for (int n : {2, 4, 8, 16, 32}) {
      const Multipatch mp = cubed_sphere_ball(p, n);
      double surface, control;
      sphere_errors(mp, 6 * n, surface, control);
      const double map = map_error(mp, std::min(2 * n + 3, 37));
      EXPECT_LT(control, 1.5 / (n * n)) << "p=" << p << " n=" << n;
      std::printf("p=%d n=%2d  sphere max err %.3e  rate %.2f   map max err %.3e  rate %.2f   control pts off sphere %.3e\n", p,
                  n, surface, n > 2 ? std::log2(surface_errors.back() / surface) : 0.0, map,
                  n > 2 ? std::log2(map_errors.back() / map) : 0.0, control);
      if (n > 2) {
        EXPECT_LT(surface, surface_errors.back());
        EXPECT_LT(map, map_errors.back());
      }
      surface_errors.push_back(surface);
      map_errors.push_back(map);
    }
    const double surface_rate = std::log2(surface_errors[2] / surface_errors[4]) / 2;
    const double map_rate = std::log2(map_errors[2] / map_errors[4]) / 2;
    std::printf("p=%d  observed order (n = 8 -> 32): sphere %.2f, map %.2f\n", p, surface_rate, map_rate);
    EXPECT_GT(surface_rate, p + 1.0 / 3);
    EXPECT_GT(map_rate, p + 1.0 / 3);
  }
}

TEST(CubedSphere, PositiveJacobianAndVolumeConverges) {
  // det J > 0 at every Gauss point; ∫det J -> 4π/3 at order >= p+1 (the last level's rate).
  for (int p : {1, 2, 3}) {
    double previous = 0, rate = 0;
    for (int n : {1, 2, 4, 8, 16}) {
      const Multipatch mp = cubed_sphere_ball(p, n);
      const JacobianStats s = gauss_jacobian_stats(mp, (3 * p) / 2 + 1);
      EXPECT_EQ(s.nonpositive, 0) << "p=" << p << " n=" << n;
      EXPECT_GT(s.min_det, 0);
      const double error = std::abs(s.volume - kBallVolume);
      rate = n > 1 ? std::log2(previous / error) : 0.0;
      std::printf("p=%d n=%2d  volume %.15f  |V - 4pi/3| %.3e  rate %.2f  det J in [%.4f, %.4f]\n", p, n, s.volume, error,
                  rate, s.min_det, s.max_det);
      if (n > 1) {
        EXPECT_LT(error, previous) << "p=" << p << " n=" << n;
      }
      previous = error;
    }
    EXPECT_GT(rate, p + 1 - 0.3) << "p=" << p;
  }
}

TEST(CubedSphere, SinglePatchIsSingularOnItsEdges) {
  for (int p : {2, 3}) {
    double previous = 0;
    for (int n : {2, 4, 8, 16}) {
      const Multipatch mp = single_patch_ball(p, n);
      ASSERT_EQ(mp.patches.size(), 1u);
      EXPECT_TRUE(mp.interfaces.empty());
      EXPECT_EQ(mp.boundary.size(), 6u);
      const double ratio = edge_jacobian_ratio(mp.patches[0]);
      const JacobianStats s = gauss_jacobian_stats(mp, (3 * p) / 2 + 1);
      std::printf("single p=%d n=%2d  edge |det J|/mean %.3e  volume err %.3e  min det J at Gauss points %.3e (%ld <= 0)\n", p,
                  n, ratio, std::abs(s.volume - kBallVolume), s.min_det, s.nonpositive);
      // The interior stays regular while the edges become singular.
      EXPECT_GT(s.max_det, 0.1);
      if (n > 2) {
        EXPECT_LT(ratio, previous);
      }
      previous = ratio;
    }
    EXPECT_LT(previous, 0.05);
  }
}

TEST(CubedSphere, RejectsBadResolution) {
  EXPECT_THROW(cubed_sphere_ball(0, 2), std::invalid_argument);
  CubedSphereKnots k = CubedSphereKnots::uniform(2);
  k.axes[1] = {0, 0.5, 0.5, 1};  // not strictly increasing
  EXPECT_THROW(cubed_sphere_ball(2, k), std::invalid_argument);
  k.axes[1] = {0, 0.5, 0.9};  // does not end at 1
  EXPECT_THROW(cubed_sphere_ball(2, k), std::invalid_argument);
  EXPECT_THROW(single_patch_ball(2, 0), std::invalid_argument);
}
