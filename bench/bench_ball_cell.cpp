// SPDX-License-Identifier: GPL-3.0-or-later
// Micro-benchmark of ball_cell: µs per cell for the Voronoi cells of 20k random points in the unit
// ball, each cell cut by the bisectors to its k nearest neighbours (k = 15, 18, 20).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "ballmap/param/ball_cell.h"

namespace {

using ballmap::HalfSpace;
using Eigen::Vector3d;

std::vector<Vector3d> points_in_ball(int count, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Vector3d> p;
  while (static_cast<int>(p.size()) < count) {
    const Vector3d x(u(rng), u(rng), u(rng));
    if (x.squaredNorm() < 1) p.push_back(x);
  }
  return p;
}

// The k nearest neighbours of every point, from a uniform grid of spacing h: the candidates are the
// points in the 5×5×5 block of grid cells around a point's own (all points within 2h). Returns
// false if some k-th neighbour is farther than 2h (then the lists might be wrong).
bool nearest_neighbours(const std::vector<Vector3d>& p, int k, double h, std::vector<std::vector<int>>& nn) {
  const int g = static_cast<int>(std::ceil(2 / h));
  auto cell = [&](double x) { return std::clamp(static_cast<int>((x + 1) / h), 0, g - 1); };
  std::vector<std::vector<int>> grid(static_cast<std::size_t>(g) * g * g);
  for (int i = 0; i < static_cast<int>(p.size()); ++i)
    grid[(cell(p[i].x()) * g + cell(p[i].y())) * g + cell(p[i].z())].push_back(i);
  nn.assign(p.size(), {});
  std::vector<std::pair<double, int>> cand;
  for (int i = 0; i < static_cast<int>(p.size()); ++i) {
    cand.clear();
    const int cx = cell(p[i].x()), cy = cell(p[i].y()), cz = cell(p[i].z());
    for (int x = std::max(cx - 2, 0); x <= std::min(cx + 2, g - 1); ++x)
      for (int y = std::max(cy - 2, 0); y <= std::min(cy + 2, g - 1); ++y)
        for (int z = std::max(cz - 2, 0); z <= std::min(cz + 2, g - 1); ++z)
          for (int j : grid[(x * g + y) * g + z])
            if (j != i) cand.push_back({(p[j] - p[i]).squaredNorm(), j});
    if (static_cast<int>(cand.size()) < k) return false;
    std::partial_sort(cand.begin(), cand.begin() + k, cand.end());
    if (cand[k - 1].first > 4 * h * h) return false;
    for (int m = 0; m < k; ++m) nn[i].push_back(cand[m].second);
  }
  return true;
}

// The bisector half-spaces {x : (p_j - p_i)·x <= (|p_j|² - |p_i|²)/2} of every point to its neighbours.
std::vector<std::vector<HalfSpace>> voronoi_halfspaces(const std::vector<Vector3d>& p,
                                                       const std::vector<std::vector<int>>& nn) {
  std::vector<std::vector<HalfSpace>> cells(p.size());
  for (std::size_t i = 0; i < p.size(); ++i)
    for (int j : nn[i]) cells[i].push_back({p[j] - p[i], (p[j].squaredNorm() - p[i].squaredNorm()) / 2, j});
  return cells;
}

}  // namespace

int main() {
  constexpr int kPoints = 20000, kRepeats = 5;
  const std::vector<Vector3d> p = points_in_ball(kPoints, 20160901);
  std::printf("ball_cell on the Voronoi cells of %d random points in the unit ball (best of %d runs)\n", kPoints,
              kRepeats);
  std::printf("%4s %12s %14s %14s %10s %16s\n", "k", "us/cell", "us/inner cell", "us/outer cell", "facets",
              "sum vol - 4pi/3");
  for (int k : {15, 18, 20}) {
    std::vector<std::vector<int>> nn;
    if (!nearest_neighbours(p, k, 0.1, nn)) {
      std::printf("%4d: neighbour search failed\n", k);
      return 1;
    }
    const auto cells = voronoi_halfspaces(p, nn);
    ballmap::BallCell cell;
    double best = 1e300, best_inner = 1e300, best_outer = 1e300, volume = 0;
    std::size_t facets = 0, outer = 0;
    for (int run = 0; run < kRepeats; ++run) {
      double inner_time = 0, outer_time = 0;
      volume = 0;
      facets = outer = 0;
      const auto start = std::chrono::steady_clock::now();
      for (const auto& hs : cells) {
        const auto t0 = std::chrono::steady_clock::now();
        ballmap::ball_cell(hs, cell);
        const auto t1 = std::chrono::steady_clock::now();
        const double us = std::chrono::duration<double, std::micro>(t1 - t0).count();
        (cell.sphere_area > 0 ? outer_time : inner_time) += us;
        outer += cell.sphere_area > 0;
        volume += cell.volume;
        facets += cell.facets.size();
      }
      const double total = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
      best = std::min(best, total / kPoints);
      best_inner = std::min(best_inner, inner_time / static_cast<double>(kPoints - outer));
      best_outer = std::min(best_outer, outer_time / static_cast<double>(outer));
    }
    std::printf("%4d %12.2f %14.2f %14.2f %10.2f %16.3g\n", k, best, best_inner, best_outer,
                static_cast<double>(facets) / kPoints, volume - 4 * std::numbers::pi / 3);
  }
  return 0;
}
