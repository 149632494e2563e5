// SPDX-License-Identifier: GPL-3.0-or-later
// ball_cell: convex cells cut by the unit ball against closed forms, an independent quadrature,
// Monte Carlo, partitions of the ball, and degenerate positions.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <map>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include <Eigen/Geometry>

#include "ballmap/param/ball_cell.h"

using namespace ballmap;
using Eigen::Vector3d;

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kBallVolume = 4 * kPi / 3;

double facet_area(const BallCell& c, int id) {
  double a = 0;
  for (const BallCellFacet& f : c.facets)
    if (f.id == id) a += f.area;
  return a;
}

double total_facet_area(const BallCell& c) {
  double a = 0;
  for (const BallCellFacet& f : c.facets) a += f.area;
  return a;
}

Vector3d random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  Vector3d v(g(rng), g(rng), g(rng));
  return v.normalized();
}

// A rotation taking e_z to u.
Eigen::Matrix3d rotation_to(const Vector3d& u) {
  return Eigen::Quaterniond::FromTwoVectors(Vector3d::UnitZ(), u).toRotationMatrix();
}

// The cube |x - c|_inf <= s as six half-spaces, ids 0..5.
std::vector<HalfSpace> cube(const Vector3d& c, double s) {
  std::vector<HalfSpace> hs;
  for (int axis = 0; axis < 3; ++axis)
    for (double sign : {1.0, -1.0}) {
      const Vector3d n = sign * Vector3d::Unit(axis);
      hs.push_back({n, n.dot(c) + s, static_cast<int>(hs.size())});
    }
  return hs;
}

bool inside(const std::vector<HalfSpace>& hs, const Vector3d& x) {
  for (const HalfSpace& h : hs)
    if (h.n.dot(x) > h.b) return false;
  return true;
}

void expect_same_cell(const BallCell& a, const BallCell& b, double tol) {
  EXPECT_NEAR(a.volume, b.volume, tol);
  EXPECT_NEAR((a.volume * a.centroid - b.volume * b.centroid).norm(), 0, tol);
  EXPECT_NEAR(a.sphere_area, b.sphere_area, tol);
  EXPECT_NEAR((a.sphere_moment - b.sphere_moment).norm(), 0, tol);
  EXPECT_NEAR(total_facet_area(a), total_facet_area(b), tol);
}

// Closed forms for {u·x <= d} ∩ B: the ball minus the cap u·x >= d, whose volume is
// π(1-d)²(2+d)/3 and whose moment along u is ∫_d^1 z π(1 - z²) dz = π(1 - d²)²/4.
struct HalfBall {
  double volume, centroid, sphere_area, facet_area;
  explicit HalfBall(double d)
      : volume(kBallVolume - kPi * (1 - d) * (1 - d) * (2 + d) / 3),
        centroid(-kPi * (1 - d * d) * (1 - d * d) / 4 / volume),
        sphere_area(2 * kPi * (1 + d)),
        facet_area(kPi * (1 - d * d)) {}
};

}  // namespace

TEST(BallCell, HalfSpaceIsBallMinusCap) {
  std::mt19937_64 rng(1);
  for (double d : {-0.95, -0.5, 0.0, 0.3, 0.7, 0.999}) {
    const HalfBall expect(d);
    for (int trial = 0; trial < 3; ++trial) {
      const Vector3d u = trial == 0 ? Vector3d::UnitZ() : random_unit(rng);
      const double scale = trial == 2 ? 3.7 : 1.0;  // n need not be a unit vector
      const HalfSpace h{scale * u, scale * d, 42};
      const BallCell c = ball_cell(std::span(&h, 1));
      SCOPED_TRACE(testing::Message() << "d = " << d << ", trial " << trial);
      EXPECT_NEAR(c.volume, expect.volume, 1e-14);
      EXPECT_NEAR((c.volume * c.centroid - expect.volume * expect.centroid * u).norm(), 0, 1e-15);
      EXPECT_NEAR((c.centroid - expect.centroid * u).norm(), 0, 1e-15 / c.volume);
      EXPECT_NEAR(c.sphere_area, expect.sphere_area, 1e-13);
      // ∫_{S ∩ P} x dA along u is ∫_{-1}^{d} z 2π dz = π(d² - 1).
      EXPECT_NEAR((c.sphere_moment - kPi * (d * d - 1) * u).norm(), 0, 1e-13);
      ASSERT_EQ(c.facets.size(), 1u);
      EXPECT_EQ(c.facets[0].id, 42);
      EXPECT_NEAR(c.facets[0].area, expect.facet_area, 1e-13);
    }
  }
  EXPECT_NEAR(HalfBall(0).centroid, -3.0 / 8, 1e-15);  // the half ball's centroid is at 3/8
}

TEST(BallCell, Slab) {
  for (double a : {0.05, 0.4, 0.9}) {
    const std::vector<HalfSpace> hs = {{{0, 0, 1}, a, 0}, {{0, 0, -1}, a, 1}};
    const BallCell c = ball_cell(hs);
    EXPECT_NEAR(c.volume, 2 * kPi * (a - a * a * a / 3), 1e-14);
    EXPECT_NEAR(c.centroid.norm(), 0, 1e-14);
    EXPECT_NEAR(c.sphere_area, 4 * kPi * a, 1e-13);  // Archimedes: the band's area is 2π × height
    EXPECT_NEAR(facet_area(c, 0), kPi * (1 - a * a), 1e-14);
    EXPECT_NEAR(facet_area(c, 1), kPi * (1 - a * a), 1e-14);
  }
}

TEST(BallCell, OctantHasTheOriginAtAVertex) {
  const std::vector<HalfSpace> hs = {{{-1, 0, 0}, 0, 0}, {{0, -1, 0}, 0, 1}, {{0, 0, -1}, 0, 2}};
  const BallCell c = ball_cell(hs);
  EXPECT_NEAR(c.volume, kPi / 6, 1e-15);
  EXPECT_NEAR((c.centroid - Vector3d::Constant(3.0 / 8)).norm(), 0, 1e-14);
  EXPECT_NEAR(c.sphere_area, kPi / 2, 1e-14);
  EXPECT_NEAR((c.sphere_moment - Vector3d::Constant(kPi / 4)).norm(), 0, 1e-14);
  for (int id = 0; id < 3; ++id) EXPECT_NEAR(facet_area(c, id), kPi / 4, 1e-15);
}

TEST(BallCell, WedgeHasTheOriginOnAnEdge) {
  // The wedge |azimuth - φ0| <= β/2 about a random axis: volume (β/2π)(4π/3), sphere area 2β,
  // centroid 3π sin(β/2)/(8β) along the bisector (∫ r sinθ cos φ r² sinθ dr dθ dφ = π sin(β/2)/4).
  std::mt19937_64 rng(2);
  for (double beta : {0.3, 1.0, 2.5, kPi, 4.0}) {
    const Eigen::Matrix3d R = rotation_to(random_unit(rng));
    const Vector3d bisector = R * Vector3d::UnitX();
    // Outer normals of the two bounding half-planes through the axis R e_z.
    const Vector3d n1 = R * Vector3d(-std::sin(beta / 2), std::cos(beta / 2), 0);
    const Vector3d n2 = R * Vector3d(-std::sin(beta / 2), -std::cos(beta / 2), 0);
    if (beta > kPi) continue;  // a wedge wider than π is not convex
    const std::vector<HalfSpace> hs = {{n1, 0, 0}, {n2, 0, 1}};
    const BallCell c = ball_cell(hs);
    SCOPED_TRACE(testing::Message() << "beta = " << beta);
    EXPECT_NEAR(c.volume, 2 * beta / 3, 1e-14);
    EXPECT_NEAR(c.sphere_area, 2 * beta, 1e-14);
    EXPECT_NEAR((c.centroid - 3 * kPi * std::sin(beta / 2) / (8 * beta) * bisector).norm(), 0, 1e-14);
    if (beta < kPi) {
      EXPECT_NEAR(facet_area(c, 0), kPi / 2, 1e-14);
      EXPECT_NEAR(facet_area(c, 1), kPi / 2, 1e-14);
    } else {  // two planes within rounding of each other: one facet, split between them
      EXPECT_NEAR(total_facet_area(c), kPi, 1e-14);
    }
  }
}

TEST(BallCell, CellContainingTheBall) {
  for (const std::vector<HalfSpace>& hs :
       {std::vector<HalfSpace>{}, cube(Vector3d::Zero(), 1.0), cube(Vector3d(0.5, -3, 1), 5.0),
        std::vector<HalfSpace>{{{0, 0, 0}, 1.0, 7}, {{1, 1, 1}, std::sqrt(3.0), 8}}}) {
    const BallCell c = ball_cell(hs);
    EXPECT_NEAR(c.volume, kBallVolume, 1e-14);
    EXPECT_NEAR(c.centroid.norm(), 0, 1e-15);
    EXPECT_NEAR(c.sphere_area, 4 * kPi, 1e-14);
    EXPECT_NEAR(c.sphere_moment.norm(), 0, 1e-15);
    EXPECT_TRUE(c.facets.empty());
  }
}

TEST(BallCell, CellDisjointFromTheBall) {
  // Each plane of the second and third cuts the ball, but their cells miss it.
  for (const std::vector<HalfSpace>& hs :
       {std::vector<HalfSpace>{{{0, 0, -1}, -1.5, 0}}, std::vector<HalfSpace>{{{-1, 0, 0}, -0.8, 0}, {{0, -1, 0}, -0.8, 1}},
        cube(Vector3d(0.9, 0.9, 0.9), 0.3), std::vector<HalfSpace>{{{0, 0, 0}, -1.0, 3}},
        std::vector<HalfSpace>{{{0, 0, 1}, 0.2, 0}, {{0, 0, -1}, -0.3, 1}}}) {
    const BallCell c = ball_cell(hs);
    EXPECT_NEAR(c.volume, 0, 1e-15);
    EXPECT_NEAR(c.sphere_area, 0, 1e-14);
    EXPECT_NEAR(total_facet_area(c), 0, 1e-14);
    EXPECT_EQ(c.centroid, Vector3d::Zero());
  }
}

TEST(BallCell, CubeInsideTheBallIsAPolyhedron) {
  const Vector3d centre(0.1, -0.05, 0.2);
  const double s = 0.4;  // the farthest corner is at distance 0.9
  const BallCell c = ball_cell(cube(centre, s));
  EXPECT_NEAR(c.volume, 8 * s * s * s, 1e-14);
  EXPECT_NEAR((c.centroid - centre).norm(), 0, 1e-13);
  EXPECT_NEAR(c.sphere_area, 0, 1e-13);
  ASSERT_EQ(c.facets.size(), 6u);
  for (const BallCellFacet& f : c.facets) EXPECT_NEAR(f.area, 4 * s * s, 1e-14);
}

namespace {

// Area of the square [-s, s]² inside the disk of radius ρ: the disk minus the four circular
// segments beyond the square's sides, each ρ² acos(s/ρ) - s √(ρ² - s²).
double square_in_disk(double s, double rho) {
  if (rho <= s) return kPi * rho * rho;
  if (rho >= s * std::sqrt(2.0)) return 4 * s * s;
  return kPi * rho * rho - 4 * (rho * rho * std::acos(s / rho) - s * std::sqrt(rho * rho - s * s));
}

// Angle of the circle of radius ρ inside the square [-s, s]².
double circle_in_square(double s, double rho) {
  if (rho <= s) return 2 * kPi;
  if (rho >= s * std::sqrt(2.0)) return 0;
  return 2 * kPi - 8 * std::acos(s / rho);
}

// ∫_a^b f by composite 20-point Gauss–Legendre after the substitution x = a + (b - a)(3t² - 2t³),
// whose vanishing derivative at both ends smooths the √-type kinks of the integrands there.
double integrate(const std::function<double(double)>& f, double a, double b) {
  constexpr int kNodes = 20, kPanels = 16;
  double node[kNodes], weight[kNodes];
  for (int i = 0; i < kNodes; ++i) {  // Newton on the Legendre polynomial P_20
    double x = std::cos(kPi * (i + 0.75) / (kNodes + 0.5)), dp = 0;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1, p1 = x;
      for (int k = 2; k <= kNodes; ++k) {
        const double p2 = ((2 * k - 1) * x * p1 - (k - 1) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      dp = kNodes * (x * p1 - p0) / (x * x - 1);
      const double dx = p1 / dp;
      x -= dx;
      if (std::abs(dx) < 1e-16) break;
    }
    node[i] = x;
    weight[i] = 2 / ((1 - x * x) * dp * dp);
  }
  double sum = 0;
  for (int panel = 0; panel < kPanels; ++panel)
    for (int i = 0; i < kNodes; ++i) {
      const double t = (panel + (node[i] + 1) / 2) / kPanels;
      const double x = a + (b - a) * t * t * (3 - 2 * t), dx = (b - a) * 6 * t * (1 - t);
      sum += weight[i] / 2 / kPanels * f(x) * dx;
    }
  return sum;
}

}  // namespace

TEST(BallCell, CubeCuttingTheSphereMatchesSliceQuadrature) {
  // For the cube [-s, s]³ the slices z = const are squares cut by disks of radius √(1 - z²):
  // volume = ∫ square_in_disk dz and, since the sphere's area element is dz dφ (Archimedes),
  // sphere area = ∫ circle_in_square dz, both over |z| <= s, split at the kinks of the integrands.
  for (double s : {0.6, 0.7, 0.9}) {
    auto slice_area = [s](double z) { return square_in_disk(s, std::sqrt(1 - z * z)); };
    auto slice_angle = [s](double z) { return circle_in_square(s, std::sqrt(1 - z * z)); };
    std::vector<double> knots = {0, s};
    for (double rho : {s, s * std::sqrt(2.0)})
      if (rho < 1 && std::sqrt(1 - rho * rho) < s) knots.push_back(std::sqrt(1 - rho * rho));
    std::sort(knots.begin(), knots.end());
    double volume = 0, sphere = 0;
    for (std::size_t k = 0; k + 1 < knots.size(); ++k) {
      volume += 2 * integrate(slice_area, knots[k], knots[k + 1]);
      sphere += 2 * integrate(slice_angle, knots[k], knots[k + 1]);
    }
    const BallCell c = ball_cell(cube(Vector3d::Zero(), s));
    SCOPED_TRACE(testing::Message() << "s = " << s);
    EXPECT_NEAR(c.volume, volume, 1e-12);
    EXPECT_NEAR(c.sphere_area, sphere, 1e-12);
    EXPECT_NEAR(c.centroid.norm(), 0, 1e-13);
    ASSERT_EQ(c.facets.size(), 6u);
    for (const BallCellFacet& f : c.facets) EXPECT_NEAR(f.area, square_in_disk(s, std::sqrt(1 - s * s)), 1e-13);
  }
}

namespace {

// Monte Carlo estimates with their standard errors: volume and moment from N uniform points in
// [-1, 1]³, sphere area from N uniform directions, each facet's area from N points uniform in
// its plane's disk.
struct MonteCarlo {
  double volume = 0, volume_sigma = 0, sphere = 0, sphere_sigma = 0;
  Vector3d moment = Vector3d::Zero(), moment_sigma = Vector3d::Zero();
  std::map<int, std::pair<double, double>> facet;  // id -> (area, sigma)
};

std::vector<MonteCarlo> monte_carlo(const std::vector<std::vector<HalfSpace>>& cells, long n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  const std::size_t m = cells.size();
  std::vector<double> hits(m, 0), sphere_hits(m, 0);
  std::vector<Vector3d> sum(m, Vector3d::Zero()), sum2(m, Vector3d::Zero());
  for (long i = 0; i < n; ++i) {
    const Vector3d x(u(rng), u(rng), u(rng));
    if (x.squaredNorm() > 1) continue;
    for (std::size_t c = 0; c < m; ++c)
      if (inside(cells[c], x)) {
        hits[c] += 1;
        sum[c] += x;
        sum2[c] += x.cwiseProduct(x);
      }
  }
  for (long i = 0; i < n / 4; ++i) {
    const Vector3d w = random_unit(rng);
    for (std::size_t c = 0; c < m; ++c) sphere_hits[c] += inside(cells[c], w);
  }
  std::vector<MonteCarlo> out(m);
  for (std::size_t c = 0; c < m; ++c) {
    MonteCarlo& e = out[c];
    const double p = hits[c] / n;
    e.volume = 8 * p;
    e.volume_sigma = 8 * std::sqrt(p * (1 - p) / n);
    e.moment = 8 * sum[c] / n;
    const Vector3d second = sum2[c] / n;
    e.moment_sigma = 8 * (second - (sum[c] / n).cwiseProduct(sum[c] / n)).cwiseSqrt() / std::sqrt(double(n));
    const double q = sphere_hits[c] / (n / 4);
    e.sphere = 4 * kPi * q;
    e.sphere_sigma = 4 * kPi * std::sqrt(q * (1 - q) / (n / 4));
    for (const HalfSpace& h : cells[c]) {
      const Vector3d un = h.n.normalized();
      const double d = h.b / h.n.norm();
      if (std::abs(d) >= 1) continue;
      const double r = std::sqrt(1 - d * d);
      const Eigen::Matrix3d R = rotation_to(un);
      const long k = n / 40;
      double in = 0;
      for (long i = 0; i < k; ++i) {
        double a, b;
        do {
          a = u(rng);
          b = u(rng);
        } while (a * a + b * b > 1);
        const Vector3d y = d * un + R * Vector3d(r * a, r * b, 0);
        bool ok = true;
        for (const HalfSpace& g : cells[c])
          if (&g != &h && g.n.dot(y) > g.b) ok = false;
        in += ok;
      }
      const double f = in / k;
      e.facet[h.id] = {kPi * r * r * f, kPi * r * r * std::sqrt(f * (1 - f) / k)};
    }
  }
  return out;
}

// Random cells around a random point c (|c| < 0.8): planes u·x <= u·c + t, some cutting the
// sphere, some not, some far outside the ball; the last few cells have only 1-3 planes
// (unbounded) or exclude the origin.
std::vector<std::vector<HalfSpace>> random_cells(int count, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0, 1);
  std::vector<std::vector<HalfSpace>> cells;
  for (int i = 0; i < count; ++i) {
    Vector3d c;
    do c = 0.8 * Vector3d(2 * unit(rng) - 1, 2 * unit(rng) - 1, 2 * unit(rng) - 1);
    while (c.norm() > 0.8);
    const int planes = i < count - 3 ? 4 + static_cast<int>(unit(rng) * 9) : 1 + i % 3;
    std::vector<HalfSpace> hs;
    for (int k = 0; k < planes; ++k) {
      const Vector3d u = random_unit(rng);
      const double t = 0.05 + 0.9 * unit(rng);
      const double scale = 0.5 + 2 * unit(rng);
      hs.push_back({scale * u, scale * (u.dot(c) + t), 100 + k});
    }
    cells.push_back(hs);
  }
  return cells;
}

}  // namespace

// A box of size ε at the sphere, [x0, 2] × [-ε, ε] × [-1.1ε, 1.1ε] with x0 = 1 - 1.3ε, in random
// orientations: its volume ∫∫ (√(1 - y² - z²) - x0) dy dz and its sphere area ∫∫ dy dz / √(1 - y² - z²)
// to a relative 1e-8 for ε down to 1e-4 (whose volume, ~1e-12, is 1e-16 of the ball's).
TEST(BallCell, SmallCellAtTheSphereIsRelativelyAccurate) {
  std::mt19937_64 rng(17);
  for (double eps : {1e-2, 1e-3, 1e-4}) {
    const double x0 = 1 - 1.3 * eps, a = eps, b = 1.1 * eps;
    auto height = [&](double y, double z) {
      const double rho2 = y * y + z * z;
      return (1 - x0) - rho2 / (1 + std::sqrt(1 - rho2));
    };
    const double volume = integrate([&](double y) { return integrate([&](double z) { return height(y, z); }, -b, b); }, -a, a);
    const double sphere = integrate(
        [&](double y) { return integrate([&](double z) { return 1 / std::sqrt(1 - y * y - z * z); }, -b, b); }, -a, a);
    for (int trial = 0; trial < 20; ++trial) {
      const Eigen::Matrix3d R = rotation_to(random_unit(rng));
      const Vector3d lo = R * Vector3d(x0, -a, -b), hi = R * Vector3d(2, a, b);
      std::vector<HalfSpace> hs;
      for (int axis = 0; axis < 3; ++axis) {
        const Vector3d n = R.col(axis);
        hs.push_back({n, n.dot(hi), 2 * axis});
        hs.push_back({-n, -n.dot(lo), 2 * axis + 1});
      }
      const BallCell c = ball_cell(hs);
      EXPECT_NEAR(c.volume / volume, 1, 1e-8) << "eps " << eps << ", trial " << trial;
      EXPECT_NEAR(c.sphere_area / sphere, 1, 1e-8) << "eps " << eps << ", trial " << trial;
    }
  }
}

TEST(BallCell, RandomCellsMatchMonteCarlo) {
  const auto cells = random_cells(10, 7);
  const auto mc = monte_carlo(cells, 10'000'000, 11);
  int cutting = 0, inner = 0;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const BallCell c = ball_cell(cells[i]);
    const MonteCarlo& e = mc[i];
    SCOPED_TRACE(testing::Message() << "cell " << i);
    EXPECT_NEAR(c.volume, e.volume, 4 * e.volume_sigma + 1e-12);
    const Vector3d moment = c.volume * c.centroid;
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(moment[k], e.moment[k], 4 * e.moment_sigma[k] + 1e-12);
    EXPECT_NEAR(c.sphere_area, e.sphere, 4 * e.sphere_sigma + 1e-12);
    for (const auto& [id, area] : e.facet) EXPECT_NEAR(facet_area(c, id), area.first, 4 * area.second + 1e-12);
    // The planar facets and the spherical face close up: Σ u_i A_i + ∫_S x dA = 0.
    Vector3d flux = c.sphere_moment;
    for (const HalfSpace& h : cells[i]) flux += h.n.normalized() * facet_area(c, h.id);
    EXPECT_NEAR(flux.norm(), 0, 1e-13);
    cutting += c.sphere_area > 0.01 && c.sphere_area < 4 * kPi - 0.01;
    for (const auto& [id, area] : e.facet) inner += area.first > 0.01;
  }
  EXPECT_GE(cutting, 7);  // the test exercises cells that cut the sphere...
  EXPECT_GE(inner, 30);   // ... with many facets
}

namespace {

// The power cells of `sites` with weights w: cell i = {x : |x - p_i|² - w_i <= |x - p_j|² - w_j
// for all j}, i.e. (p_j - p_i)·x <= (|p_j|² - w_j - |p_i|² + w_i)/2, the facet id being j.
std::vector<std::vector<HalfSpace>> power_cells(const std::vector<Vector3d>& sites, const std::vector<double>& w) {
  std::vector<std::vector<HalfSpace>> cells(sites.size());
  for (std::size_t i = 0; i < sites.size(); ++i)
    for (std::size_t j = 0; j < sites.size(); ++j)
      if (i != j)
        cells[i].push_back({sites[j] - sites[i],
                            (sites[j].squaredNorm() - w[j] - sites[i].squaredNorm() + w[i]) / 2, static_cast<int>(j)});
  return cells;
}

// The cells partition the ball: volumes add up to 4π/3, moments to 0, sphere areas to 4π, sphere
// moments to 0, and both sides report the same area for a shared facet.
void expect_partition(const std::vector<std::vector<HalfSpace>>& cells, double tol) {
  double volume = 0, sphere = 0;
  Vector3d moment = Vector3d::Zero(), sphere_moment = Vector3d::Zero();
  std::vector<BallCell> result;
  for (const auto& hs : cells) {
    result.push_back(ball_cell(hs));
    const BallCell& c = result.back();
    EXPECT_GE(c.volume, -1e-15);
    volume += c.volume;
    moment += c.volume * c.centroid;
    sphere += c.sphere_area;
    sphere_moment += c.sphere_moment;
  }
  EXPECT_NEAR(volume, kBallVolume, tol);
  EXPECT_NEAR(moment.norm(), 0, tol);
  EXPECT_NEAR(sphere, 4 * kPi, tol);
  EXPECT_NEAR(sphere_moment.norm(), 0, tol);
  int shared = 0;
  for (std::size_t i = 0; i < result.size(); ++i)
    for (std::size_t j = i + 1; j < result.size(); ++j) {
      const double a = facet_area(result[i], static_cast<int>(j)), b = facet_area(result[j], static_cast<int>(i));
      EXPECT_NEAR(a, b, tol) << "facet between cells " << i << " and " << j;
      shared += a > 0;
    }
  EXPECT_GT(shared, static_cast<int>(cells.size()));
}

}  // namespace

TEST(BallCell, VoronoiCellsPartitionTheBall) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 3; ++trial) {
    std::vector<Vector3d> sites;
    while (sites.size() < 20) {
      const Vector3d x(u(rng), u(rng), u(rng));
      if (x.norm() < 1) sites.push_back(x);
    }
    expect_partition(power_cells(sites, std::vector<double>(sites.size(), 0.0)), 1e-12);
  }
}

TEST(BallCell, PowerCellsPartitionTheBall) {
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Vector3d> sites;
  std::vector<double> w;
  while (sites.size() < 30) {
    const Vector3d x(u(rng), u(rng), u(rng));
    if (x.norm() < 1) {
      sites.push_back(x);
      w.push_back(0.1 * u(rng));  // some cells may end up empty
    }
  }
  expect_partition(power_cells(sites, w), 1e-12);
}

TEST(BallCell, SymmetricLatticesPartitionTheBall) {
  // Planes through the origin and cell vertices at the origin and on the sphere: the 8 sites
  // (±1/2, ±1/2, ±1/2) give the octants; the 3×3×3 grid of spacing 1/2 a cube [-1/4, 1/4]³ in
  // the middle, many planes through the origin and vertices (±1/4, ±1/4, ±1/4)... on every cell.
  std::vector<Vector3d> corners, grid;
  for (int v = 0; v < 8; ++v) corners.push_back(0.5 * Vector3d(v & 1 ? 1 : -1, v & 2 ? 1 : -1, v & 4 ? 1 : -1));
  for (int i = -1; i <= 1; ++i)
    for (int j = -1; j <= 1; ++j)
      for (int k = -1; k <= 1; ++k) grid.push_back(0.5 * Vector3d(i, j, k));
  const auto octants = power_cells(corners, std::vector<double>(8, 0.0));
  expect_partition(octants, 1e-13);
  for (const auto& hs : octants) EXPECT_NEAR(ball_cell(hs).volume, kPi / 6, 1e-15);
  const auto cells = power_cells(grid, std::vector<double>(27, 0.0));
  expect_partition(cells, 1e-13);
  const BallCell middle = ball_cell(cells[13]);
  EXPECT_NEAR(middle.volume, 0.125, 1e-15);
  EXPECT_NEAR(middle.sphere_area, 0, 1e-14);
  EXPECT_EQ(middle.facets.size(), 6u);
}

TEST(BallCell, TangentPlanes) {
  // d = ±(1 - 1e-15): a facet of radius ~4.5e-8; results are finite and continuous.
  for (double d : {1 - 1e-15, -(1 - 1e-15), 1.0, -1.0}) {
    const HalfSpace h{{0, 0.6, 0.8}, d, 0};
    const BallCell c = ball_cell(std::span(&h, 1));
    const HalfBall expect(d);
    EXPECT_NEAR(c.volume, expect.volume, 1e-15);
    EXPECT_NEAR(c.sphere_area, expect.sphere_area, 1e-14);
    EXPECT_NEAR(facet_area(c, 0), std::abs(d) < 1 ? kPi * (1 - d) * (1 + d) : 0.0, 1e-20);
    EXPECT_TRUE(c.centroid.allFinite());
  }
  // A cube face tangent to the sphere from inside or outside.
  for (double s : {1 - 1e-15, 1.0, 1 + 1e-15}) expect_same_cell(ball_cell(cube(Vector3d::Zero(), s)), ball_cell({}), 1e-13);
}

TEST(BallCell, CellVertexOnTheSphere) {
  // The cube's corners lie on the sphere for s = 1/√3; neighbouring sizes agree to first order.
  const double s = 1 / std::sqrt(3.0);
  const BallCell c = ball_cell(cube(Vector3d::Zero(), s));
  EXPECT_NEAR(c.volume, 8 * s * s * s, 1e-14);
  EXPECT_NEAR(c.sphere_area, 0, 1e-13);
  for (double eps : {1e-9, -1e-9, 1e-14, -1e-14}) {
    const BallCell near = ball_cell(cube(Vector3d::Zero(), s + eps));
    EXPECT_NEAR(near.volume, c.volume, 30 * std::abs(eps));
    EXPECT_NEAR(near.sphere_area, c.sphere_area, 30 * std::abs(eps) + 1e-13);
    EXPECT_NEAR(total_facet_area(near), total_facet_area(c), 30 * std::abs(eps) + 1e-13);
  }
  // A power cell with its vertex exactly at (0, 0, 1): sites around the north pole.
  const std::vector<HalfSpace> hs = {{{1, 0, 0}, 0, 0}, {{0, 1, 0}, 0, 1}, {{-1, -1, 1}, 1, 2}};
  const BallCell v = ball_cell(hs);
  for (double eps : {1e-12, -1e-12}) {
    std::vector<HalfSpace> moved = hs;
    moved[2].b += eps;
    expect_same_cell(ball_cell(moved), v, 1e-11);
  }
  EXPECT_GT(v.volume, 0);
}

TEST(BallCell, PlanesThroughTheOrigin) {
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 20; ++trial) {
    // Two or three random planes through the origin (the origin on an edge or at a vertex of P),
    // plus a few random ones; results continuous in the planes' offsets.
    std::vector<HalfSpace> hs;
    const int through = 2 + trial % 2;
    for (int k = 0; k < through; ++k) hs.push_back({random_unit(rng), 0.0, k});
    for (int k = 0; k < 3; ++k) hs.push_back({random_unit(rng), 0.6, 10 + k});
    const BallCell c = ball_cell(hs);
    EXPECT_TRUE(std::isfinite(c.volume) && c.centroid.allFinite());
    for (double eps : {1e-11, -1e-11, 1e-300}) {
      std::vector<HalfSpace> moved = hs;
      for (int k = 0; k < through; ++k) moved[k].b = (k % 2 ? -eps : eps);
      expect_same_cell(ball_cell(moved), c, 1e-10);
    }
  }
}

TEST(BallCell, CoincidentPlanes) {
  const std::vector<HalfSpace> base = cube(Vector3d(0.1, 0.2, -0.1), 0.7);
  const BallCell c = ball_cell(base);
  // The same plane again (also scaled): nothing changes; the first copy keeps the facet.
  std::vector<HalfSpace> twice = base;
  twice.push_back({base[0].n, base[0].b, 77});
  twice.push_back({2 * base[2].n, 2 * base[2].b, 78});
  twice.push_back({3 * base[4].n, 3 * base[4].b, 79});
  const BallCell d = ball_cell(twice);
  expect_same_cell(d, c, 1e-14);
  EXPECT_NEAR(facet_area(d, 0), facet_area(c, 0), 1e-14);
  EXPECT_EQ(facet_area(d, 77), 0);
  EXPECT_EQ(facet_area(d, 78), 0);
  // Opposite copies make a flat cell.
  const std::vector<HalfSpace> flat = {{{0, 0, 1}, 0.3, 0}, {{0, 0, -1}, -0.3, 1}};
  const BallCell f = ball_cell(flat);
  EXPECT_NEAR(f.volume, 0, 1e-15);
  EXPECT_NEAR(f.sphere_area, 0, 1e-14);
}

TEST(BallCell, NearlyParallelPlanes) {
  // A second plane tilted by ε against z <= 0.3 (through the same line, or shifted by 1e-9):
  // the cell moves by O(ε), continuously.
  const HalfSpace h{{0, 0, 1}, 0.3, 0};
  const BallCell one = ball_cell(std::span(&h, 1));
  const double r = std::sqrt(1 - 0.09);
  for (double eps : {1e-7, 1e-10, 1e-13, 1e-16}) {
    for (double offset : {0.0, 1e-9}) {
      const std::vector<HalfSpace> hs = {h, {{eps, 0, 1}, 0.3 + offset, 1}};
      expect_same_cell(ball_cell(hs), one, 4 * eps + 4 * offset + 1e-14);
    }
    // The thin wedge 0.3 + εx <= z <= 0.3 - εx (x <= 0), of volume ≈ ∫_{half disk} 2ε|x| dA = 4εr³/3.
    const std::vector<HalfSpace> thin = {{{eps, 0, 1}, 0.3, 0}, {{eps, 0, -1}, -0.3, 1}};
    const BallCell w = ball_cell(thin);
    if (eps >= 1e-10) {
      EXPECT_NEAR(w.volume, 4 * eps * r * r * r / 3, 1e-6 * eps + 1e-15) << "eps = " << eps;
      EXPECT_NEAR(facet_area(w, 0), kPi * r * r / 2, 1e-6) << "eps = " << eps;
      EXPECT_NEAR(facet_area(w, 0), facet_area(w, 1), 1e-6) << "eps = " << eps;
    } else {  // thinner than the on-plane tolerance: flattened, its volume still right absolutely
      EXPECT_NEAR(w.volume, 4 * eps * r * r * r / 3, 1e-12) << "eps = " << eps;
      EXPECT_LE(total_facet_area(w), 2 * kPi * r * r + 1e-12) << "eps = " << eps;
    }
  }
  // A thin slab: volume ≈ 2t × the disk area.
  const double t = 1e-9;
  const std::vector<HalfSpace> slab = {{{0, 0, 1}, 0.3 + t, 0}, {{0, 0, -1}, -0.3 + t, 1}};
  EXPECT_NEAR(ball_cell(slab).volume, 2 * t * kPi * r * r, 1e-14);
}

TEST(BallCell, ZeroNormalAndBadInput) {
  const std::vector<HalfSpace> all = {{{0, 0, 0}, 0.0, 0}}, none = {{{0, 0, 0}, -1e-300, 0}};
  EXPECT_NEAR(ball_cell(all).volume, kBallVolume, 1e-15);
  EXPECT_EQ(ball_cell(none).volume, 0);
  const std::vector<HalfSpace> bad = {{{0, 0, 1}, 0.5, 0}, {{0, NAN, 1}, 0.5, 9}};
  EXPECT_THROW(ball_cell(bad), std::invalid_argument);
  const std::vector<HalfSpace> inf = {{{0, 0, 1}, INFINITY, 3}};
  EXPECT_THROW(ball_cell(inf), std::invalid_argument);
}

TEST(BallCell, ReusingTheOutputGivesTheSameResult) {
  const auto cells = random_cells(5, 9);
  BallCell reused;
  for (const auto& hs : cells) {
    ball_cell(hs, reused);
    const BallCell fresh = ball_cell(hs);
    EXPECT_EQ(reused.volume, fresh.volume);
    EXPECT_EQ(reused.centroid, fresh.centroid);
    ASSERT_EQ(reused.facets.size(), fresh.facets.size());
  }
}
