// SPDX-License-Identifier: GPL-3.0-or-later
// flipfix/: synthetic tangles of a ball map (a Kuhn cube grid mapped onto the unit ball),
// repaired to no inverted tet and no folded sphere triangle, certified by exact predicates.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <numbers>
#include <set>
#include <vector>

#include <Eigen/Geometry>
#include <tbb/global_control.h>

#include "ballmap/core/boundary.h"
#include "ballmap/core/geometry.h"
#include "ballmap/core/orientation.h"
#include "ballmap/flipfix/clustering.h"
#include "ballmap/flipfix/detection.h"
#include "ballmap/flipfix/flip_repair.h"
#include "ballmap/flipfix/region.h"
#include "ballmap/flipfix/untangling_energy.h"
#include "test_meshes.h"

namespace ballmap {
namespace {

// Deterministic pseudo-random numbers in [-1, 1) (splitmix64), the same on every platform.
class Random {
 public:
  explicit Random(uint64_t seed) : state_(seed) {}
  double uniform() {
    uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    z ^= z >> 31;
    return 2.0 * static_cast<double>(z >> 11) / 9007199254740992.0 - 1.0;
  }

 private:
  uint64_t state_;
};

// The source (an n³ Kuhn cube grid, centred, of volume 4π/3) and its ball image by the
// elliptical grid map of the cube onto the ball, the boundary on the sphere at unit norm.
struct BallCase {
  TetMesh source;
  RowMatrixX3d ball;
  RowMatrixX3i F;
  std::vector<int> boundary;
  double h = 0;  // grid spacing in the ball
};

BallCase ball_case(int n) {
  BallCase c;
  c.source = testing::cube_grid(n, n, n);
  const double half = 0.5 * n;
  const double side = std::cbrt(4.0 * std::numbers::pi / 3.0);
  c.ball.resize(c.source.num_vertices(), 3);
  for (int v = 0; v < c.source.num_vertices(); ++v) {
    const Eigen::Vector3d p = (c.source.V.row(v).transpose() - Eigen::Vector3d::Constant(half)) / half;
    const Eigen::Vector3d q = p.cwiseProduct(p);
    c.ball.row(v) << p.x() * std::sqrt(1 - q.y() / 2 - q.z() / 2 + q.y() * q.z() / 3),
        p.y() * std::sqrt(1 - q.z() / 2 - q.x() / 2 + q.z() * q.x() / 3),
        p.z() * std::sqrt(1 - q.x() / 2 - q.y() / 2 + q.x() * q.y() / 3);
    c.source.V.row(v) = p.transpose() * (side / 2);
  }
  c.F = boundary_faces(c.source.T);
  c.boundary = boundary_vertices(c.F);
  for (int v : c.boundary) c.ball.row(v).normalize();
  c.h = 2.0 / n;
  return c;
}

std::vector<char> boundary_flags(const BallCase& c) {
  std::vector<char> flags(c.ball.rows(), 0);
  for (int v : c.boundary) flags[v] = 1;
  return flags;
}

int count_inverted(const TetMesh& source, const RowMatrixX3d& X) {
  int n = 0;
  for (int t = 0; t < source.num_tets(); ++t)
    n += orient3d(X.row(source.T(t, 0)), X.row(source.T(t, 1)), X.row(source.T(t, 2)), X.row(source.T(t, 3))) <= 0;
  return n;
}

int count_folded(const RowMatrixX3i& F, const RowMatrixX3d& X) {
  int n = 0;
  for (int f = 0; f < F.rows(); ++f)
    n += orient3d(Eigen::Vector3d::Zero(), X.row(F(f, 0)), X.row(F(f, 1)), X.row(F(f, 2))) <= 0;
  return n;
}

// The det floors of c's tets for delta.
Eigen::VectorXd floors(const BallCase& c, double delta) { return det_floors(c.source.T, boundary_flags(c), delta); }

// The vertices of the bad tets (default delta) and folded triangles of X.
std::vector<int> defect_vertices(const BallCase& c, const RowMatrixX3d& X) {
  std::vector<int> v;
  for (int t : bad_tets(c.source.T, X, target_volumes(c.source), floors(c, FlipRepairOptions{}.delta)))
    for (int i = 0; i < 4; ++i) v.push_back(c.source.T(t, i));
  for (int f : folded_faces(c.F, X))
    for (int i = 0; i < 3; ++i) v.push_back(c.F(f, i));
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  return v;
}

bool same_bits(const RowMatrixX3d& a, const RowMatrixX3d& b, int v) {
  return std::memcmp(a.row(v).eval().data(), b.row(v).eval().data(), 3 * sizeof(double)) == 0;
}

// The interior vertex nearest to p.
int interior_vertex_near(const BallCase& c, const Eigen::Vector3d& p) {
  const std::vector<char> on_sphere = boundary_flags(c);
  int best = -1;
  for (int v = 0; v < c.ball.rows(); ++v)
    if (!on_sphere[v] && (best < 0 || (c.ball.row(v).transpose() - p).squaredNorm() <
                                          (c.ball.row(best).transpose() - p).squaredNorm()))
      best = v;
  return best;
}

int boundary_vertex_near(const BallCase& c, const Eigen::Vector3d& p) {
  int best = c.boundary[0];
  for (int v : c.boundary)
    if ((c.ball.row(v).transpose() - p).squaredNorm() < (c.ball.row(best).transpose() - p).squaredNorm()) best = v;
  return best;
}

// Moves interior vertex v a fraction past the centroid of the face opposite it in its k-th tet.
void push_through_face(const BallCase& c, RowMatrixX3d& X, int v, int k, double fraction) {
  const VertexTets vt = vertex_tets(c.source.T, c.source.num_vertices());
  const int t = vt.tet[vt.offset[v] + k];
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (int i = 0; i < 4; ++i)
    if (c.source.T(t, i) != v) centroid += X.row(c.source.T(t, i)).transpose() / 3;
  X.row(v) += (1 + fraction) * (centroid.transpose() - X.row(v));
}

// Random displacements of the interior vertices within radius r of centre, by up to amplitude.
void shake(const BallCase& c, RowMatrixX3d& X, const Eigen::Vector3d& centre, double r, double amplitude,
           uint64_t seed) {
  Random random(seed);
  const std::vector<char> on_sphere = boundary_flags(c);
  for (int v = 0; v < X.rows(); ++v) {
    if (on_sphere[v] || (c.ball.row(v).transpose() - centre).norm() > r) continue;
    const Eigen::Vector3d d(random.uniform(), random.uniform(), random.uniform());
    X.row(v) += amplitude * d.transpose();
  }
}

// Everything a repair must satisfy, checked independently of the report.
void expect_repaired(const BallCase& c, const RowMatrixX3d& input, const RowMatrixX3d& output,
                     const FlipRepairReport& report) {
  EXPECT_EQ(count_inverted(c.source, output), 0);
  EXPECT_EQ(count_folded(c.F, output), 0);
  EXPECT_EQ(report.inverted_after, 0);
  EXPECT_EQ(report.folded_after, 0);
  EXPECT_EQ(report.bad_after, 0);
  EXPECT_EQ(report.unresolved_clusters, 0);
  EXPECT_TRUE(report.remaining_tets.empty());
  EXPECT_TRUE(report.remaining_faces.empty());
  EXPECT_EQ(report.outside_ball_after, 0);
  const std::vector<char> on_sphere = boundary_flags(c);
  for (int v = 0; v < output.rows(); ++v) {
    if (on_sphere[v]) {
      EXPECT_NEAR(output.row(v).norm(), 1.0, 1e-12) << "boundary vertex " << v;
    } else {
      EXPECT_LE(output.row(v).squaredNorm(), 1.0) << "interior vertex " << v;
    }
  }
  // Locality: only freed vertices move.
  std::vector<char> freed(output.rows(), 0);
  for (int v : report.freed) freed[v] = 1;
  int moved = 0;
  for (int v = 0; v < output.rows(); ++v) {
    const bool same = same_bits(input, output, v);
    moved += !same;
    if (!freed[v]) {
      EXPECT_TRUE(same) << "vertex " << v << " moved outside the freed regions";
    }
  }
  EXPECT_EQ(moved, report.vertices_moved);
  EXPECT_LE(report.vertices_moved, report.free_vertices);
  EXPECT_EQ(report.free_vertices, static_cast<int>(report.freed.size()));
}

// Locality in graph terms: each moved vertex is within max_rings_used of a defect of the input.
void expect_within_rings(const BallCase& c, const RowMatrixX3d& input, const RowMatrixX3d& output, int rings) {
  const RingRegion reach = ring_region(vertex_graph(c.source.T, c.source.num_vertices()), defect_vertices(c, input), rings);
  std::vector<char> near(output.rows(), 0);
  for (int v : reach.free) near[v] = 1;
  for (int v = 0; v < output.rows(); ++v)
    if (!same_bits(input, output, v)) {
      EXPECT_TRUE(near[v]) << "vertex " << v << " is farther than " << rings << " rings";
    }
}

TEST(FlipFix, TheSyntheticBallMapIsValid) {
  const BallCase c = ball_case(8);
  EXPECT_EQ(count_inverted(c.source, c.ball), 0);
  EXPECT_EQ(count_folded(c.F, c.ball), 0);
  EXPECT_TRUE(bad_tets(c.source.T, c.ball, target_volumes(c.source), floors(c, 1e-3)).empty());
  EXPECT_NEAR(target_volumes(c.source).sum(), 4 * std::numbers::pi / 3, 1e-12);
}

TEST(FlipFix, ChiIsTheRegularizedDeterminant) {
  EXPECT_NEAR(chi(2.0, 0.0), 2.0, 1e-15);
  EXPECT_NEAR(chi(-2.0, 1e-3), 1e-6 / 8, 1e-12);  // ε² / (4 |D|) for D < 0, no cancellation
  EXPECT_GT(chi(-1e3, 1e-10), 0.0);
  const double D = 0.3, eps = 0.7, step = 1e-6;
  EXPECT_NEAR(chi_derivative(D, eps), (chi(D + step, eps) - chi(D - step, eps)) / (2 * step), 1e-8);
}

namespace {

// grad (the energy's gradient at x) against central differences at every stride-th parameter.
void expect_gradient_matches_finite_differences(const UntanglingEnergy& energy, const std::vector<double>& x,
                                                const std::vector<double>& grad, std::size_t stride) {
  for (std::size_t i = 0; i < x.size(); i += stride) {
    const double step = 1e-7;
    std::vector<double> plus = x, minus = x;
    plus[i] += step;
    minus[i] -= step;
    const double fd = (energy.evaluate(plus.data(), nullptr) - energy.evaluate(minus.data(), nullptr)) / (2 * step);
    EXPECT_NEAR(grad[i], fd, 1e-5 * std::max(1.0, std::abs(fd))) << "parameter " << i;
  }
}

}  // namespace

TEST(FlipFix, EnergyGradientMatchesFiniteDifferences) {
  BallCase c = ball_case(4);
  RowMatrixX3d X = c.ball;
  const int v = interior_vertex_near(c, Eigen::Vector3d(0.5, 0.5, 0.0));
  push_through_face(c, X, v, 0, 0.3);
  const RingRegion region = ring_region(vertex_graph(c.source.T, c.source.num_vertices()), {v}, 1);
  const RegionGeometry g = region_geometry(
      c.source, std::cbrt(4 * std::numbers::pi / 3 / total_volume(c.source)), target_volumes(c.source),
      floors(c, 1e-3), X, boundary_flags(c), region, vertex_tets(c.source.T, c.source.num_vertices()), c.F,
      vertex_faces(c.F, c.source.num_vertices()));
  ASSERT_FALSE(g.faces.empty());  // the 1-ring of a vertex near the centre of a 4³ grid reaches the sphere
  std::vector<double> x(3 * g.num_free);
  for (int i = 0; i < g.num_free; ++i)
    for (int k = 0; k < 3; ++k) x[3 * i + k] = X(g.vertex[i], k);
  const UntanglingEnergy energy(g, 0.5, 0.2);
  std::vector<double> grad(x.size());
  energy.evaluate(x.data(), grad.data());
  EXPECT_LT(energy.min_det(x.data()).tet, 0.0);
  expect_gradient_matches_finite_differences(energy, x, grad, 1);
}

// A region of more tets than are evaluated on one thread: its energy and gradient are the same bits
// on 1 and 2 threads, and the gradient matches finite differences.
TEST(FlipFix, LargeRegionEnergyIsTheSameOnAnyNumberOfThreads) {
  const BallCase c = ball_case(12);
  RowMatrixX3d X = c.ball;
  shake(c, X, Eigen::Vector3d::Zero(), 0.5, 0.8 * c.h, 3);
  const int nv = c.source.num_vertices();
  const RingRegion region = ring_region(vertex_graph(c.source.T, nv), {0}, nv);
  const RegionGeometry g = region_geometry(
      c.source, std::cbrt(4 * std::numbers::pi / 3 / total_volume(c.source)), target_volumes(c.source),
      floors(c, 1e-3), X, boundary_flags(c), region, vertex_tets(c.source.T, nv), c.F, vertex_faces(c.F, nv));
  ASSERT_GT(g.tets.size(), 8192u);
  std::vector<double> x(3 * g.num_free);
  for (int i = 0; i < g.num_free; ++i)
    for (int k = 0; k < 3; ++k) x[3 * i + k] = X(g.vertex[i], k);
  const UntanglingEnergy energy(g, 0.8, 0.1);
  auto evaluate = [&](int threads, std::vector<double>& grad, UntanglingEnergy::MinDet& m) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    grad.assign(x.size(), 0);
    const double e = energy.evaluate(x.data(), grad.data());
    m = energy.min_det(x.data());
    return e;
  };
  std::vector<double> grad1, grad2;
  UntanglingEnergy::MinDet m1, m2;
  const double e1 = evaluate(1, grad1, m1), e2 = evaluate(2, grad2, m2);
  EXPECT_LT(m1.tet, 0.0);
  EXPECT_EQ(std::memcmp(&e1, &e2, sizeof e1), 0);
  EXPECT_EQ(std::memcmp(grad1.data(), grad2.data(), sizeof(double) * grad1.size()), 0);
  EXPECT_EQ(m1.tet, m2.tet);
  EXPECT_EQ(m1.margin, m2.margin);
  expect_gradient_matches_finite_differences(energy, x, grad1, x.size() / 7);
}

TEST(FlipFix, NothingBadComesBackBitForBit) {
  const BallCase c = ball_case(8);
  RowMatrixX3d X = c.ball;
  const FlipRepairReport r = repair_flips(c.source, X, c.boundary);
  EXPECT_EQ(std::memcmp(X.data(), c.ball.data(), sizeof(double) * X.size()), 0);
  EXPECT_EQ(r.inverted_before, 0);
  EXPECT_EQ(r.folded_before, 0);
  EXPECT_EQ(r.bad_before, 0);
  EXPECT_EQ(r.clusters, 0);
  EXPECT_EQ(r.vertices_moved, 0);
  EXPECT_EQ(r.free_vertices, 0);
}

TEST(FlipFix, OneInvertedTet) {
  const BallCase c = ball_case(10);
  const Eigen::VectorXd target = target_volumes(c.source);
  // The first incident tet of a vertex near the centre whose push inverts exactly that tet.
  const int v = interior_vertex_near(c, Eigen::Vector3d(0.05, -0.1, 0.15));
  RowMatrixX3d X = c.ball;
  for (int k = 0; count_inverted(c.source, X) != 1; ++k) {
    ASSERT_LT(k, 24) << "no single-tet inversion found";
    X = c.ball;
    push_through_face(c, X, v, k, 0.01);
  }
  const RowMatrixX3d input = X;
  const FlipRepairReport r = repair_flips(c.source, X, c.boundary);
  EXPECT_EQ(r.inverted_before, 1);
  EXPECT_EQ(r.clusters, 1);
  EXPECT_EQ(r.max_rings_used, 2);
  expect_repaired(c, input, X, r);
  expect_within_rings(c, input, X, r.max_rings_used);
}

// A tet with all four vertices on the sphere and two faces on it (a crease of the source
// surface) is positive only while its two sphere triangles' common edge is locally Delaunay on
// the sphere; its det J is O(h²), so its floor is 0, not delta. Pulling the opposite vertex of
// one triangle across the other's circumcircle inverts it; the repair moves the sphere vertices
// back (lion_vase_L had two such tets left before the ε = 1 start).
TEST(FlipFix, InvertedTetInscribedInTheSphere) {
  const BallCase c = ball_case(6);
  const std::vector<char> on_sphere = boundary_flags(c);
  const Eigen::VectorXd floor = det_floors(c.source.T, on_sphere, 1e-3);
  std::set<std::array<int, 3>> boundary;
  for (int f = 0; f < c.F.rows(); ++f) {
    std::array<int, 3> k{c.F(f, 0), c.F(f, 1), c.F(f, 2)};
    std::sort(k.begin(), k.end());
    boundary.insert(k);
  }
  RowMatrixX3d X = c.ball;
  bool found = false;
  for (int t = 0; t < c.source.num_tets() && !found; ++t) {
    const std::array<int, 4> v{c.source.T(t, 0), c.source.T(t, 1), c.source.T(t, 2), c.source.T(t, 3)};
    const bool inscribed = on_sphere[v[0]] && on_sphere[v[1]] && on_sphere[v[2]] && on_sphere[v[3]];
    EXPECT_EQ(floor[t], inscribed ? 0.0 : 1e-3) << "tet " << t;
    if (!inscribed) continue;
    for (int skip = 0; skip < 4 && !found; ++skip) {  // the vertex d with face (others) not on the sphere
      std::array<int, 3> others;
      for (int i = 0, k = 0; i < 4; ++i)
        if (i != skip) others[k++] = v[i];
      std::sort(others.begin(), others.end());
      if (boundary.count(others)) continue;
      // Pull d along the sphere toward the midpoint of the far edge until the tet inverts.
      const Eigen::Vector3d d = c.ball.row(v[skip]).transpose();
      const Eigen::Vector3d m = (c.ball.row(others[0]) + c.ball.row(others[1]) + c.ball.row(others[2])).transpose() / 3;
      for (double s = 0.05; s < 1 && !found; s += 0.05) {
        X = c.ball;
        X.row(v[skip]) = (d + s * (m - d)).normalized().transpose();
        found = count_inverted(c.source, X) >= 1 && orient3d(X.row(v[0]), X.row(v[1]), X.row(v[2]), X.row(v[3])) < 0;
      }
    }
  }
  ASSERT_TRUE(found) << "no inscribed tet could be inverted";
  const RowMatrixX3d input = X;
  const FlipRepairReport r = repair_flips(c.source, X, c.boundary);
  EXPECT_GE(r.inverted_before, 1);
  expect_repaired(c, input, X, r);
}

TEST(FlipFix, TenInvertedTetsAroundOneVertex) {
  const BallCase c = ball_case(10);
  RowMatrixX3d X = c.ball;
  const int v = interior_vertex_near(c, Eigen::Vector3d(-0.2, 0.1, 0.1));
  X.row(v) += Eigen::RowVector3d(2.5, 1.4, -0.9) * c.h;
  const int inverted = count_inverted(c.source, X);
  ASSERT_GE(inverted, 8);
  ASSERT_LE(inverted, 20);
  const RowMatrixX3d input = X;
  const FlipRepairReport r = repair_flips(c.source, X, c.boundary);
  EXPECT_EQ(r.inverted_before, inverted);
  expect_repaired(c, input, X, r);
  expect_within_rings(c, input, X, r.max_rings_used);
  EXPECT_LT(r.volume_after.p95, std::log(2.0));
  EXPECT_GT(r.volume_after.p5, -std::log(2.0));
}

TEST(FlipFix, HundredsOfInvertedTetsInARandomTangle) {
  const BallCase c = ball_case(14);
  RowMatrixX3d X = c.ball;
  shake(c, X, Eigen::Vector3d(0.1, -0.1, 0.05), 0.4, 0.9 * c.h, 7);
  const int inverted = count_inverted(c.source, X);
  ASSERT_GE(inverted, 100);
  const RowMatrixX3d input = X;
  const FlipRepairReport r = repair_flips(c.source, X, c.boundary);
  EXPECT_EQ(r.inverted_before, inverted);
  expect_repaired(c, input, X, r);
  expect_within_rings(c, input, X, r.max_rings_used);
  EXPECT_LT(r.volume_after.p95, std::log(2.0));
  EXPECT_GT(r.volume_after.p5, -std::log(2.0));
}

TEST(FlipFix, FoldedSphereTriangles) {
  const BallCase c = ball_case(10);
  RowMatrixX3d X = c.ball;
  // Slide a boundary vertex on the sphere past a neighbour on the sphere.
  const int v = boundary_vertex_near(c, Eigen::Vector3d(0.3, 0.5, 0.8).normalized());
  const int w = boundary_vertex_near(c, (c.ball.row(v).transpose() + Eigen::Vector3d(c.h, 0, 0)).normalized());
  ASSERT_NE(v, w);
  X.row(v) = (X.row(w) + 0.6 * (X.row(w) - X.row(v))).normalized();
  ASSERT_GT(count_folded(c.F, X), 0);
  const RowMatrixX3d input = X;
  const FlipRepairReport r = repair_flips(c.source, X, c.boundary);
  EXPECT_GT(r.folded_before, 0);
  expect_repaired(c, input, X, r);
  expect_within_rings(c, input, X, r.max_rings_used);
}

TEST(FlipFix, TangleTouchingTheBoundary) {
  const BallCase c = ball_case(10);
  RowMatrixX3d X = c.ball;
  // An interior vertex next to the sphere pushed out past the boundary triangles, and a
  // boundary vertex beside it slid along the sphere.
  const Eigen::Vector3d dir = Eigen::Vector3d(-0.4, 0.7, 0.6).normalized();
  const int v = interior_vertex_near(c, 0.9 * dir);
  X.row(v) = 0.999 * X.row(v).normalized();
  const int b = boundary_vertex_near(c, dir);
  X.row(b) = (X.row(b) + 1.5 * c.h * Eigen::RowVector3d(1, 0, 0)).normalized();
  ASSERT_GT(count_inverted(c.source, X), 0);
  const RowMatrixX3d input = X;
  const FlipRepairReport r = repair_flips(c.source, X, c.boundary);
  EXPECT_GT(r.inverted_before, 0);
  expect_repaired(c, input, X, r);
  expect_within_rings(c, input, X, r.max_rings_used);
}

TEST(FlipFix, ManyTanglesOnAHundredThousandTetBall) {
  const BallCase c = ball_case(26);  // 6 · 26³ = 105456 tets
  RowMatrixX3d X = c.ball;
  Random random(11);
  for (int k = 0; k < 40; ++k) {
    const Eigen::Vector3d centre = 0.8 * Eigen::Vector3d(random.uniform(), random.uniform(), random.uniform());
    shake(c, X, centre, 1.2 * c.h, 0.8 * c.h, 100 + k);
  }
  const int inverted = count_inverted(c.source, X);
  ASSERT_GE(inverted, 200);
  const RowMatrixX3d input = X;
  const FlipRepairReport r = repair_flips(c.source, X, c.boundary);
  expect_repaired(c, input, X, r);
  std::printf("%d tets, %d inverted in %d clusters: repaired in %.3f s (%ld tet and triangle evaluations), %d vertices "
              "freed, %d moved, rings <= %d, log volume ratio p5 %.3f p95 %.3f\n",
              c.source.num_tets(), r.inverted_before, r.clusters, r.seconds, r.work, r.free_vertices, r.vertices_moved,
              r.max_rings_used, r.volume_after.p5, r.volume_after.p95);
  // Its cost, counted (8.1·10⁶ evaluations when written): the regions stay small.
  EXPECT_LT(r.work, 16'000'000);
  EXPECT_LT(r.volume_after.p95, std::log(2.0));
  // Deterministic: the same input gives the same output, bit for bit.
  RowMatrixX3d again = input;
  repair_flips(c.source, again, c.boundary);
  EXPECT_EQ(std::memcmp(again.data(), X.data(), sizeof(double) * X.size()), 0);
}

TEST(FlipFix, EscalatesToMoreRingsAndMergedRegions) {
  // A ball of vertices translated by 3.5 grid steps: freeing only the defects' vertices
  // (0 rings) leaves the translated core fixed, so the schedule must go on to the merge rounds.
  const BallCase c = ball_case(14);
  RowMatrixX3d X = c.ball;
  const Eigen::Vector3d centre(0.1, -0.05, 0.1);
  for (int v = 0; v < X.rows(); ++v)
    if ((c.ball.row(v).transpose() - centre).norm() < 4 * c.h) X(v, 0) += 3.5 * c.h;
  const RowMatrixX3d input = X;
  FlipRepairOptions options;
  options.initial_rings = 0;
  options.max_rings = 0;
  const FlipRepairReport r = repair_flips(c.source, X, c.boundary, options);
  EXPECT_GT(r.inverted_before, 100);
  EXPECT_GT(r.max_rings_used, 0);
  expect_repaired(c, input, X, r);
  expect_within_rings(c, input, X, r.max_rings_used);
}

TEST(FlipFix, ReportsWhatIsLeftWhenOutOfWork) {
  const BallCase c = ball_case(8);
  RowMatrixX3d X = c.ball;
  shake(c, X, Eigen::Vector3d::Zero(), 0.3, 1.2 * c.h, 5);
  const RowMatrixX3d input = X;
  FlipRepairOptions options;
  options.work_limit = 0;
  const FlipRepairReport r = repair_flips(c.source, X, c.boundary, options);
  EXPECT_GT(r.inverted_before, 0);
  EXPECT_EQ(r.inverted_after, r.inverted_before);
  EXPECT_EQ(r.unresolved_clusters, r.clusters);
  EXPECT_EQ(static_cast<int>(r.remaining_tets.size()), r.bad_after);
  EXPECT_EQ(std::memcmp(X.data(), input.data(), sizeof(double) * X.size()), 0);
}

TEST(FlipFix, BadInputThrows) {
  const BallCase c = ball_case(3);
  RowMatrixX3d short_ball = c.ball.topRows(5);
  EXPECT_THROW(repair_flips(c.source, short_ball, c.boundary), std::invalid_argument);
  RowMatrixX3d X = c.ball;
  EXPECT_THROW(repair_flips(c.source, X, {-1}), std::invalid_argument);
  TetMesh flat = c.source;
  std::swap(flat.T(0, 1), flat.T(0, 2));
  EXPECT_THROW(repair_flips(flat, X, c.boundary), std::invalid_argument);
}

}  // namespace
}  // namespace ballmap

