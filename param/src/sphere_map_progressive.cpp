// SPDX-License-Identifier: GPL-3.0-or-later
// The progressive spherical embedding (Praun & Hoppe, "Spherical parametrization and remeshing",
// ACM SIGGRAPH 2003, §3): half-edge collapses down to a tetrahedron, then the vertex splits in
// reverse, each new vertex placed inside its 1-ring on S² and relaxed with the rest.
#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>
#include <limits>
#include <numbers>
#include <queue>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "ballmap/core/orientation.h"
#include "mobius_centering.h"
#include "sphere_map_methods.h"

namespace ballmap::sphere {

namespace {

using Eigen::Vector3d;

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// One half-edge collapse `removed` -> `kept`: the two triangles on the edge are deleted, every
// other triangle of `removed` has that corner re-pointed to `kept`.
struct Collapse {
  int removed = -1, kept = -1;
  std::array<int, 2> deleted{-1, -1};
  std::vector<std::pair<int, int>> repointed;  // (triangle, corner)
};

// The surface as it is coarsened and refined: current triangles, which are alive, and the alive
// triangles around each vertex.
struct Hierarchy {
  RowMatrixX3i F;
  std::vector<char> face_alive;
  std::vector<std::vector<int>> faces_of;  // vertex -> its alive triangles
  int alive_vertices = 0;

  void unlink(int v, int f) {
    std::vector<int>& list = faces_of[v];
    list.erase(std::find(list.begin(), list.end(), f));
  }

  // The vertices sharing a triangle with v, sorted.
  std::vector<int> neighbours(int v) const {
    std::vector<int> n;
    for (int f : faces_of[v])
      for (int i = 0; i < 3; ++i)
        if (F(f, i) != v) n.push_back(F(f, i));
    std::sort(n.begin(), n.end());
    n.erase(std::unique(n.begin(), n.end()), n.end());
    return n;
  }

  // The link condition of a closed triangulation: u and v share exactly the two vertices
  // opposite their edge, so that the collapse leaves a triangulation of the sphere (and the
  // tetrahedron, 4 vertices, is never collapsed).
  bool collapsible(int u, int v) const {
    if (alive_vertices <= 4) return false;
    const std::vector<int> nu = neighbours(u), nv = neighbours(v);
    if (!std::binary_search(nu.begin(), nu.end(), v)) return false;
    std::vector<int> common;
    std::set_intersection(nu.begin(), nu.end(), nv.begin(), nv.end(), std::back_inserter(common));
    return common.size() == 2;
  }

  Collapse collapse(int u, int v) {
    Collapse c;
    c.removed = u;
    c.kept = v;
    int deleted = 0;
    for (int f : std::vector<int>(faces_of[u])) {
      int corner = -1;
      bool has_v = false;
      for (int i = 0; i < 3; ++i) {
        if (F(f, i) == u) corner = i;
        if (F(f, i) == v) has_v = true;
      }
      if (has_v) {
        face_alive[f] = 0;
        for (int i = 0; i < 3; ++i)
          if (F(f, i) != u) unlink(F(f, i), f);
        c.deleted[deleted++] = f;
      } else {
        F(f, corner) = v;
        faces_of[v].push_back(f);
        c.repointed.emplace_back(f, corner);
      }
    }
    faces_of[u].clear();
    --alive_vertices;
    return c;
  }

  void split(const Collapse& c) {
    for (const auto& [f, corner] : c.repointed) {
      F(f, corner) = c.removed;
      unlink(c.kept, f);
      faces_of[c.removed].push_back(f);
    }
    for (int f : c.deleted) {
      face_alive[f] = 1;
      for (int i = 0; i < 3; ++i) faces_of[F(f, i)].push_back(f);
    }
    ++alive_vertices;
  }
};

// A triangle's reference shape: its cotangents and squared edge lengths (edge i opposite corner i)
// and its area.
struct Reference {
  std::array<double, 3> cot, length2;
  double area = 0;
};

// The reference of a triangle of the coarsened surface: the source triangle (A, B, C) scaled to
// `area` where it is well shaped (quality 4√3·area/Σ l² at least kMinQuality), else the
// equilateral triangle of that area: collapses leave needles whose own shape says nothing.
Reference reference(const Vector3d& A, const Vector3d& B, const Vector3d& C, double area) {
  constexpr double kMinQuality = 0.25;
  const std::array<Vector3d, 3> edge = {C - B, A - C, B - A};
  const double source_area = 0.5 * (B - A).cross(C - A).norm();
  const double sum2 = edge[0].squaredNorm() + edge[1].squaredNorm() + edge[2].squaredNorm();
  Reference r;
  r.area = area;
  if (4 * std::sqrt(3.0) * source_area >= kMinQuality * sum2) {
    const double scale = area / source_area;
    for (int i = 0; i < 3; ++i) {
      r.cot[i] = -edge[(i + 1) % 3].dot(edge[(i + 2) % 3]) / (2 * source_area);
      r.length2[i] = edge[i].squaredNorm() * scale;
    }
  } else {
    r.cot.fill(1 / std::sqrt(3.0));
    r.length2.fill(4 * area / std::sqrt(3.0));
  }
  return r;
}

// Symmetric Dirichlet energy of the linear map from the reference triangle onto the flat triangle
// (a, b, c) spanned by points on S² (Smith & Schaefer, "Bijective parameterization with free
// boundaries", SIGGRAPH 2015): area_ref (|J|²_F + |J⁻¹|²_F) = ½ Σ_i cot θ_i |e_i|² +
// area_ref / (4 area(abc)²) Σ_i d_i l_i², θ_i and l_i the reference's angles and edges, e_i the image
// edges and d_i the dot product of the two image edges at corner i. It is 4·area_ref at an
// isometry and infinite where the image is flat or faces the centre (det[a, b, c] <= 0): a barrier
// against folds and against squeezing a triangle.
double face_energy(const Vector3d& a, const Vector3d& b, const Vector3d& c, const Reference& r) {
  // ½ det[a, b, c]: the flat triangle's area times the distance of its plane from the centre, which
  // is ~ its area for small triangles and vanishes also where a large one's plane meets the centre.
  const double image_area = 0.5 * a.dot(b.cross(c));
  if (!(image_area > 0)) return kInfinity;
  const double dirichlet =
      0.5 * (r.cot[0] * (c - b).squaredNorm() + r.cot[1] * (a - c).squaredNorm() + r.cot[2] * (b - a).squaredNorm());
  const double d_a = (b - a).dot(c - a), d_b = (c - b).dot(a - b), d_c = (a - c).dot(b - c);
  return dirichlet + r.area / (4 * image_area * image_area) * (d_a * r.length2[0] + d_b * r.length2[1] + d_c * r.length2[2]);
}

class ProgressiveEmbedding {
 public:
  explicit ProgressiveEmbedding(const SurfaceOperator& op)
      : V_(op.V), n_(static_cast<int>(op.V.rows())), mass_(op.mass * (4 * std::numbers::pi / op.mass.sum())) {
    h_.F = op.F;
    h_.face_alive.assign(op.F.rows(), 1);
    h_.faces_of.resize(n_);
    for (int f = 0; f < op.F.rows(); ++f)
      for (int i = 0; i < 3; ++i) h_.faces_of[op.F(f, i)].push_back(f);
    h_.alive_vertices = n_;
    X_.setZero(n_, 3);
  }

  RowMatrixX3d run() {
    while (h_.alive_vertices > 4 && coarsen()) {
    }
    if (h_.alive_vertices != 4)
      throw std::runtime_error("progressive sphere map: the surface did not coarsen to a tetrahedron (" +
                               std::to_string(h_.alive_vertices) + " vertices left)");
    embed_tetrahedron();
    int next_sweep = 8;
    for (std::size_t k = collapses_.size(); k-- > 0;) {
      const Collapse& c = collapses_[k];
      h_.split(c);
      mass_[c.kept] -= mass_[c.removed];
      place(c);
      relax(c.removed, kNewVertexSteps);
      relax(c.kept, kNewVertexSteps);
      for (int w : h_.neighbours(c.removed)) relax(w, 1);
      relax(c.removed, kNewVertexSteps);
      if (h_.alive_vertices >= next_sweep) {
        sweep(2);
        next_sweep *= 2;
      }
    }
    sweep(kFinalSweeps);
    return X_;
  }

 private:
  static constexpr int kFinalSweeps = 8;
  static constexpr int kNewVertexSteps = 4;

  // The area a triangle should cover: each vertex's mass (its own area and that of the vertices
  // collapsed into it) shared among its triangles, so that the triangles' areas sum to 4π.
  double target_area(int f) const {
    double area = 0;
    for (int i = 0; i < 3; ++i) area += mass_[h_.F(f, i)] / static_cast<double>(h_.faces_of[h_.F(f, i)].size());
    return area;
  }

  // The alive triangles of v with their references, and the sum of their face_energy with v at p.
  struct Star {
    std::vector<std::array<Vector3d, 3>> corners;  // image positions, v's own unused
    std::vector<int> slot;                         // v's corner in each triangle
    std::vector<Reference> references;

    double energy(const Vector3d& p) const {
      double e = 0;
      for (std::size_t k = 0; k < corners.size(); ++k) {
        std::array<Vector3d, 3> x = corners[k];
        x[slot[k]] = p;
        e += face_energy(x[0], x[1], x[2], references[k]);
        if (e == kInfinity) return e;
      }
      return e;
    }
  };

  Star star(int v) const {
    Star s;
    for (int f : h_.faces_of[v]) {
      std::array<Vector3d, 3> x;
      int slot = 0;
      for (int i = 0; i < 3; ++i) {
        x[i] = X_.row(h_.F(f, i)).transpose();
        if (h_.F(f, i) == v) slot = i;
      }
      s.corners.push_back(x);
      s.slot.push_back(slot);
      s.references.push_back(reference(V_.row(h_.F(f, 0)), V_.row(h_.F(f, 1)), V_.row(h_.F(f, 2)), target_area(f)));
    }
    return s;
  }

  // The shortest and the longest chord from v to a neighbour: the scales of v's moves.
  std::pair<double, double> reach(int v) const {
    double shortest = kInfinity, longest = 0;
    for (int w : h_.neighbours(v)) {
      const double d = (X_.row(w) - X_.row(v)).norm();
      shortest = std::min(shortest, d);
      longest = std::max(longest, d);
    }
    return {shortest, longest};
  }

  // One pass of collapses, the edge of the smallest merged mass first, so that every level
  // shares the surface's area evenly among its vertices (a thin part keeps vertices in proportion
  // to its area, its layout is fixed where it still has some), over every edge that passes the
  // link condition when its turn comes. Returns whether it collapsed any.
  bool coarsen() {
    using Entry = std::pair<double, std::pair<int, int>>;
    std::priority_queue<Entry, std::vector<Entry>, std::greater<>> queue;
    auto cost = [&](int a, int b) { return mass_[a] + mass_[b]; };
    auto push = [&](int a, int b) { queue.push({cost(a, b), {std::min(a, b), std::max(a, b)}}); };
    for (int f = 0; f < h_.F.rows(); ++f)
      for (int i = 0; i < 3; ++i)
        if (h_.face_alive[f] && h_.F(f, i) < h_.F(f, (i + 1) % 3)) push(h_.F(f, i), h_.F(f, (i + 1) % 3));
    const std::size_t before = collapses_.size();
    while (!queue.empty() && h_.alive_vertices > 4) {
      const auto [queued_cost, edge] = queue.top();
      const auto [a, b] = edge;
      queue.pop();
      if (h_.faces_of[a].empty() || h_.faces_of[b].empty()) continue;
      if (cost(a, b) != queued_cost) continue;  // a later entry of this edge holds its cost
      for (const auto& [u, v] : {std::pair(a, b), std::pair(b, a)}) {
        if (!h_.collapsible(u, v)) continue;
        collapses_.push_back(h_.collapse(u, v));
        mass_[v] += mass_[u];
        for (int w : h_.neighbours(v)) push(v, w);
        break;
      }
    }
    return collapses_.size() > before;
  }

  // The last four vertices at the corners of a regular tetrahedron inscribed in S², reflected if
  // needed so that the triangles face outward, then relaxed.
  void embed_tetrahedron() {
    const std::array<Vector3d, 4> corners = {Vector3d(1, 1, 1), Vector3d(1, -1, -1), Vector3d(-1, 1, -1),
                                             Vector3d(-1, -1, 1)};
    std::vector<int> base;
    for (int v = 0; v < n_; ++v)
      if (!h_.faces_of[v].empty()) base.push_back(v);
    for (int k = 0; k < 4; ++k) X_.row(base[k]) = corners[k].normalized().transpose();
    const int f = h_.faces_of[base[0]].front();
    const Vector3d a = X_.row(h_.F(f, 0)), b = X_.row(h_.F(f, 1)), c = X_.row(h_.F(f, 2));
    if (a.dot(b.cross(c)) < 0) X_.row(base[0]).swap(X_.row(base[1]));
    sweep(kFinalSweeps);
  }

  // The split vertex u starts at the lowest-energy fold-free candidate among the normalized mean of
  // its neighbours and points on the ray from v into the wedge of the two restored triangles
  // (u, p, q), at distances longest chord × 2^-k: det[u, p, q] grows along p × q from u = v, where
  // those triangles are flat and the re-pointed ones are v's, unfolded, so short distances are
  // fold-free.
  void place(const Collapse& c) {
    const int u = c.removed, v = c.kept;
    const Star around = star(u);
    Vector3d best = Vector3d::Zero();
    double best_energy = kInfinity;
    auto consider = [&](const Vector3d& p) {
      const double e = around.energy(p);
      if (e < best_energy) {
        best_energy = e;
        best = p;
      }
    };
    const std::vector<int> ring = h_.neighbours(u);
    Vector3d mean = Vector3d::Zero();
    for (int w : ring) mean += X_.row(w).transpose();
    if (mean.norm() > 0) consider(mean.normalized());
    for (int f : h_.faces_of[u]) {  // the centroid of the mean and each of u's triangles' far edges
      Vector3d centroid = mean.normalized();
      for (int i = 0; i < 3; ++i)
        if (h_.F(f, i) != u) centroid += X_.row(h_.F(f, i)).transpose();
      consider(centroid.normalized());
    }
    Vector3d direction = Vector3d::Zero();
    for (int f : c.deleted) {
      int i = 0;
      while (h_.F(f, i) != u) ++i;
      const Vector3d p = X_.row(h_.F(f, (i + 1) % 3)), q = X_.row(h_.F(f, (i + 2) % 3));
      direction += p.cross(q).normalized();
    }
    const Vector3d x = X_.row(v).transpose();
    direction -= direction.dot(x) * x;
    direction.normalize();
    double step = 0;  // the longest chord from v to a neighbour other than u (not placed yet)
    for (int w : h_.neighbours(v))
      if (w != u) step = std::max(step, (X_.row(w) - X_.row(v)).norm());
    for (int k = 0; k < 60 && (k < 20 || best_energy == kInfinity); ++k, step /= 2)
      consider((x + step * direction).normalized());
    if (best_energy == kInfinity)
      throw std::runtime_error("progressive sphere map: no fold-free position for surface vertex " + std::to_string(u));
    X_.row(u) = best.transpose();
  }

  // A few Newton steps for v on S², in its tangent plane: gradient and Hessian of the energy by
  // central differences well inside the nearest neighbour (the gradient alone where the Hessian
  // is not positive definite), then the step, halved until it lowers the energy (every accepted
  // position folds nothing, as the energy is infinite on folds). The step is not bounded by the
  // shortest chord, so that a vertex placed very close to another moves away from it at once.
  void relax(int v, int steps) {
    for (int s = 0; s < steps; ++s) {
      const Vector3d x = X_.row(v).transpose();
      const Star around = star(v);
      const double e0 = around.energy(x);
      const auto [shortest, longest] = reach(v);
      const Vector3d t1 = x.unitOrthogonal(), t2 = x.cross(t1);
      // Differences well inside the barrier: h shrinks until no sample folds.
      Eigen::Vector2d g;
      Eigen::Matrix2d H;
      for (double h = 1e-4 * shortest; h > 1e-14 * shortest; h /= 16) {
        auto at = [&](double a, double b) { return around.energy((x + a * h * t1 + b * h * t2).normalized()); };
        const double e10 = at(1, 0), e_10 = at(-1, 0), e01 = at(0, 1), e0_1 = at(0, -1);
        const double e11 = at(1, 1), e_1_1 = at(-1, -1), e1_1 = at(1, -1), e_11 = at(-1, 1);
        g = Eigen::Vector2d((e10 - e_10) / (2 * h), (e01 - e0_1) / (2 * h));
        H(0, 0) = (e10 - 2 * e0 + e_10) / (h * h);
        H(1, 1) = (e01 - 2 * e0 + e0_1) / (h * h);
        H(0, 1) = H(1, 0) = (e11 - e1_1 - e_11 + e_1_1) / (4 * h * h);
        if (g.allFinite() && H.allFinite()) break;
      }
      if (!g.allFinite() || !H.allFinite() || g.isZero(0)) return;
      Eigen::Vector2d delta;
      if (H(0, 0) > 0 && H.determinant() > 0) {
        delta = -H.inverse() * g;
      } else {
        delta = -g.normalized() * longest;
      }
      delta *= std::min(1.0, longest / delta.norm());
      auto energy_at = [&](const Eigen::Vector2d& d) { return around.energy((x + d[0] * t1 + d[1] * t2).normalized()); };
      double e = energy_at(delta);
      for (int k = 0; k < 40 && !(e < e0); ++k) e = energy_at(delta /= 2);
      if (!(e < e0)) return;
      // Near a barrier the Newton step is a fraction of the way out: longer steps while they lower it.
      while (2 * delta.norm() <= longest) {
        const double longer = energy_at(2 * delta);
        if (!(longer < e)) break;
        e = longer;
        delta *= 2;
      }
      X_.row(v) = (x + delta[0] * t1 + delta[1] * t2).normalized().transpose();
    }
  }

  void sweep(int sweeps) {
    for (int s = 0; s < sweeps; ++s)
      for (int v = 0; v < n_; ++v)
        if (!h_.faces_of[v].empty()) relax(v, 1);
  }

  RowMatrixX3d V_;
  int n_;
  Eigen::VectorXd mass_;  // per vertex: its area (the surface scaled to 4π) and that of the vertices collapsed into it
  Hierarchy h_;
  std::vector<Collapse> collapses_;
  RowMatrixX3d X_;
};

}  // namespace

RowMatrixX3d progressive_sphere_map(const SurfaceOperator& op) {
  RowMatrixX3d X = ProgressiveEmbedding(op).run();
  RowMatrixX3d centred = X;
  mobius_centering(centred, op.mass);
  return folded_faces(op.F, centred).empty() ? centred : X;
}

}  // namespace ballmap::sphere
