// SPDX-License-Identifier: GPL-3.0-or-later
// Multipatch topology: G+Smo's side numbering, interfaces found by matching side control nets in
// any relative orientation (their direction maps checked geometrically), boundary sides, and
// the rejection of non-conforming sides.
#include <random>

#include <gtest/gtest.h>

#include "ballmap/core/multipatch.h"

using namespace ballmap;

namespace {

// The unit box at `origin` parameterized through the signed permutation `perm`/`flip` of
// (u,v,w) (x_d - origin_d = u_perm[d], or 1 - u_perm[d] if flip[d]), degree 2 with 2 elements
// per direction, control points bent by a global smooth map so the nets are not affine.
TensorVolume box(const Eigen::Vector3d& origin, std::array<int, 3> perm, std::array<bool, 3> flip) {
  const BSplineBasis b = BSplineBasis::uniform(2, 2);
  const Eigen::VectorXd g = b.greville();
  const int n = b.count();
  Eigen::Matrix<double, Eigen::Dynamic, 3> P(n * n * n, 3);
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const Eigen::Vector3d uvw(g(i), g(j), g(k));
        Eigen::Vector3d x;
        for (int d = 0; d < 3; ++d) x(d) = origin(d) + (flip[d] ? 1 - uvw(perm[d]) : uvw(perm[d]));
        x += 0.05 * Eigen::Vector3d(std::sin(x(1) + 2 * x(2)), std::cos(x(0) * x(2)), std::sin(x(0) - x(1)));
        P.row(i + n * (j + n * k)) = x.transpose();
      }
  return TensorVolume({b, b, b}, P);
}

// The parameter on interface f's second side of the point with parameter uvw on its first side.
Eigen::Vector3d across(const Interface& f, const Eigen::Vector3d& uvw) {
  Eigen::Vector3d q;
  for (int d = 0; d < 3; ++d) q(f.direction_map[d]) = f.same_orientation[d] ? uvw(d) : 1 - uvw(d);
  q(side_direction(f.second.side)) = side_at_end(f.second.side) ? 1 : 0;
  return q;
}

void expect_interfaces_geometric(const Multipatch& mp) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> U(0, 1);
  for (const Interface& f : mp.interfaces) {
    const int nd = side_direction(f.first.side);
    ASSERT_EQ(f.direction_map[nd], side_direction(f.second.side));
    ASSERT_EQ(f.same_orientation[nd], side_at_end(f.first.side) == side_at_end(f.second.side));
    for (int s = 0; s < 20; ++s) {
      Eigen::Vector3d uvw(U(rng), U(rng), U(rng));
      uvw(nd) = side_at_end(f.first.side) ? 1 : 0;
      const Eigen::Vector3d x = mp.patches[f.first.patch].point(uvw), y = mp.patches[f.second.patch].point(across(f, uvw));
      ASSERT_LT((x - y).norm(), 1e-14) << f.first.patch << ":" << side_name(f.first.side) << " / " << f.second.patch << ":"
                                       << side_name(f.second.side);
    }
  }
}

}  // namespace

TEST(Multipatch, SideNumberingFollowsGismo) {
  EXPECT_EQ(static_cast<int>(Side::west), 1);
  EXPECT_EQ(static_cast<int>(Side::back), 6);
  EXPECT_EQ(side_direction(Side::south), 1);
  EXPECT_FALSE(side_at_end(Side::south));
  EXPECT_TRUE(side_at_end(Side::north));
  EXPECT_EQ(make_side(2, true), Side::back);
  EXPECT_EQ(make_side(0, false), Side::west);
}

TEST(Multipatch, TwoBoxesShareOneInterface) {
  const Multipatch mp = build_multipatch({box({0, 0, 0}, {0, 1, 2}, {}), box({1, 0, 0}, {0, 1, 2}, {})});
  ASSERT_EQ(mp.interfaces.size(), 1u);
  const Interface& f = mp.interfaces[0];
  EXPECT_EQ(f.first, (PatchSide{0, Side::east}));
  EXPECT_EQ(f.second, (PatchSide{1, Side::west}));
  EXPECT_EQ(f.direction_map, (std::array<int, 3>{0, 1, 2}));
  EXPECT_EQ(f.same_orientation, (std::array<bool, 3>{false, true, true}));
  EXPECT_EQ(mp.boundary.size(), 10u);
  for (const PatchSide& s : mp.boundary) EXPECT_FALSE(s == f.first || s == f.second);
  expect_interfaces_geometric(mp);
}

TEST(Multipatch, EightBoxesInAnyOrientation) {
  // A 2x2x2 block of boxes, each with its own random signed permutation of (u,v,w).
  std::mt19937 rng(42);
  std::vector<TensorVolume> patches;
  for (int c = 0; c < 8; ++c) {
    std::array<int, 3> perm{0, 1, 2};
    std::shuffle(perm.begin(), perm.end(), rng);
    std::array<bool, 3> flip{};
    for (bool& f : flip) f = rng() % 2;
    patches.push_back(box(Eigen::Vector3d(c & 1, (c >> 1) & 1, (c >> 2) & 1), perm, flip));
  }
  const Multipatch mp = build_multipatch(patches);
  EXPECT_EQ(mp.interfaces.size(), 12u);
  EXPECT_EQ(mp.boundary.size(), 24u);
  expect_interfaces_geometric(mp);
  bool some_permuted = false;
  for (const Interface& f : mp.interfaces) some_permuted |= f.direction_map != std::array<int, 3>{0, 1, 2};
  EXPECT_TRUE(some_permuted);
}

TEST(Multipatch, SideControlIndexLiesOnTheSide) {
  const TensorVolume V = box({0, 0, 0}, {0, 1, 2}, {});
  const int last = V.count(0) - 1;
  EXPECT_EQ(side_control_index(V, Side::east, 0, 0), V.index(last, 0, 0));
  EXPECT_EQ(side_control_index(V, Side::north, 2, 1), V.index(2, last, 1));
  EXPECT_EQ(side_control_index(V, Side::front, 1, 3), V.index(1, 3, 0));
}

TEST(Multipatch, RejectsNonConformingSides) {
  // Same geometry, but one patch has an extra knot across the shared side.
  TensorVolume refined = box({1, 0, 0}, {0, 1, 2}, {});
  refined.insert_knot(1, 0.3);
  try {
    build_multipatch({box({0, 0, 0}, {0, 1, 2}, {}), refined});
    FAIL() << "expected a non-conforming interface";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("patch 0 side east (u=1)"), std::string::npos) << what;
    EXPECT_NE(what.find("patch 1 side west (u=0)"), std::string::npos) << what;
    EXPECT_NE(what.find("non-conforming"), std::string::npos) << what;
  }
  // A control point moved off the other net by one ulp is also non-conforming at tol 0 ...
  TensorVolume moved = box({1, 0, 0}, {0, 1, 2}, {});
  const int i = side_control_index(moved, Side::west, 1, 1);
  moved.control(i, 2) = std::nextafter(moved.control(i, 2), 10.0);
  EXPECT_THROW(build_multipatch({box({0, 0, 0}, {0, 1, 2}, {}), moved}), std::invalid_argument);
  // ... and conforming within a tolerance.
  EXPECT_EQ(build_multipatch({box({0, 0, 0}, {0, 1, 2}, {}), moved}, 1e-12).interfaces.size(), 1u);
}
