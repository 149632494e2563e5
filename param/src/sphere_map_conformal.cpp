// SPDX-License-Identifier: GPL-3.0-or-later
// The linear conformal map of the punctured sphere (Angenent, Haker, Tannenbaum, Kikinis 1999,
// "On the Laplace–Beltrami operator and brain surface flattening"; Haker et al. 2000), its
// Tutte fallback, inverse stereographic projection and Möbius centering.
#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <vector>

#include <Eigen/CholmodSupport>
#include <Eigen/Geometry>
#include <Eigen/SparseLU>

#include "ballmap/core/orientation.h"
#include "mobius_centering.h"
#include "sphere_map_methods.h"

namespace ballmap::sphere {

namespace {

using Eigen::Vector3d;
using Plane = Eigen::Matrix<double, Eigen::Dynamic, 2>;  // #V by 2: (Re z, Im z) per vertex

constexpr int kPunctureCandidates = 4;

Vector3d corner(const SurfaceOperator& op, int f, int i) { return op.V.row(op.F(f, i)).transpose(); }

// Per vertex, |Σ a_f n_f| / Σ a_f over its triangles: 1 where the 1-ring is flat, smaller
// where it bends.
Eigen::VectorXd normal_coherence(const SurfaceOperator& op) {
  RowMatrixX3d weighted = RowMatrixX3d::Zero(op.V.rows(), 3);
  Eigen::VectorXd area = Eigen::VectorXd::Zero(op.V.rows());
  for (int f = 0; f < op.F.rows(); ++f) {
    const Vector3d n2 = (corner(op, f, 1) - corner(op, f, 0)).cross(corner(op, f, 2) - corner(op, f, 0));
    for (int i = 0; i < 3; ++i) {
      weighted.row(op.F(f, i)) += n2.transpose();
      area(op.F(f, i)) += n2.norm();
    }
  }
  return weighted.rowwise().norm().cwiseQuotient(area);
}

// Score of each face as the puncture: the discrete pole is best resolved on a well-shaped
// triangle (quality 4√3·area/Σl², 1 for equilateral) in a flat neighbourhood (coherence of
// its vertices' 1-rings), and the planar image keeps most precision where it is not squeezed,
// so faces near the solid's mass centre, away from its protrusions, are preferred.
Eigen::VectorXd puncture_scores(const SurfaceOperator& op) {
  const Eigen::VectorXd coherence = normal_coherence(op);
  const Vector3d centre = (op.V.transpose() * op.mass) / op.mass.sum();
  const double radius = (op.V.rowwise() - centre.transpose()).rowwise().norm().maxCoeff();
  Eigen::VectorXd score(op.F.rows());
  for (int f = 0; f < op.F.rows(); ++f) {
    const Vector3d a = corner(op, f, 0), b = corner(op, f, 1), c = corner(op, f, 2);
    const double quality = 2 * std::sqrt(3.0) * (b - a).cross(c - a).norm() /
                           ((b - a).squaredNorm() + (c - b).squaredNorm() + (a - c).squaredNorm());
    const double flatness = std::min({coherence(op.F(f, 0)), coherence(op.F(f, 1)), coherence(op.F(f, 2))});
    const double closeness = 1 - ((a + b + c) / 3 - centre).norm() / radius;
    score(f) = quality * std::pow(flatness, 8) * closeness;
  }
  return score;
}

// The `count` best-scored faces, best first (ties by face index, so deterministic).
std::vector<int> puncture_candidates(const SurfaceOperator& op, int count) {
  const Eigen::VectorXd score = puncture_scores(op);
  std::vector<int> faces(op.F.rows());
  std::iota(faces.begin(), faces.end(), 0);
  count = std::min<int>(count, static_cast<int>(faces.size()));
  std::partial_sort(faces.begin(), faces.begin() + count, faces.end(),
                    [&](int f, int g) { return score(f) > score(g) || (score(f) == score(g) && f < g); });
  faces.resize(count);
  return faces;
}

// Index of vertex u in the system with vertex `pinned` removed.
int reduced_index(int u, int pinned) { return u < pinned ? u : u - 1; }

// Solves -K z = b with z(pinned) = 0 (K's kernel is the constants) by sparse Cholesky.
Plane solve_pinned_laplace(const Eigen::SparseMatrix<double>& K, const Plane& b, int pinned) {
  const int n = static_cast<int>(K.rows());
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(K.nonZeros());
  for (int j = 0; j < K.outerSize(); ++j)
    for (Eigen::SparseMatrix<double>::InnerIterator it(K, j); it; ++it)
      if (it.row() != pinned && it.col() != pinned)
        triplets.emplace_back(reduced_index(it.row(), pinned), reduced_index(it.col(), pinned), -it.value());
  Eigen::SparseMatrix<double> S(n - 1, n - 1);
  S.setFromTriplets(triplets.begin(), triplets.end());
  Plane rhs(n - 1, 2);
  for (int u = 0; u < n; ++u)
    if (u != pinned) rhs.row(reduced_index(u, pinned)) = b.row(u);
  Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>> cholesky(S);
  if (cholesky.info() != Eigen::Success)
    throw std::runtime_error("sphere_map: Cholesky factorization of the surface Laplacian failed");
  const Plane reduced = cholesky.solve(rhs);
  Plane z = Plane::Zero(n, 2);
  for (int u = 0; u < n; ++u)
    if (u != pinned) z.row(u) = reduced.row(reduced_index(u, pinned));
  return z;
}

// Haker et al.'s linear system: Δz = (∂/∂x - i ∂/∂y) δ_P for P in the puncture face ABC, with x
// along AB and y towards C in the face's plane. Weakly, with the linear hat functions φ of
// A, B, C: b_A = -1/|AB| + i(1-θ)/h, b_B = 1/|AB| + iθ/h, b_C = -i/h, where
// θ = ⟨C-A, B-A⟩/|AB|² locates the foot E of C's altitude on AB and h = |C - E|.
// The solution has its pole in ABC, so the rest of the surface maps inside the triangle z(ABC).
Plane linear_conformal_plane(const SurfaceOperator& op, int face) {
  const Vector3d A = corner(op, face, 0), B = corner(op, face, 1), C = corner(op, face, 2);
  const double ab = (B - A).norm();
  const double theta = (C - A).dot(B - A) / (ab * ab);
  const double h = (C - (A + theta * (B - A))).norm();
  Plane b = Plane::Zero(op.V.rows(), 2);
  b.row(op.F(face, 0)) << -1 / ab, (1 - theta) / h;
  b.row(op.F(face, 1)) << 1 / ab, theta / h;
  b.row(op.F(face, 2)) << 0, -1 / h;
  return solve_pinned_laplace(op.K, b, op.F(face, 0));
}

// Mean-value weights (Floater 2003), all positive: w_uv = (tan(α/2) + tan(β/2)) / |uv| with α, β
// the angles at u of the two triangles on edge uv. Row u of the result holds w_uv; not symmetric.
Eigen::SparseMatrix<double> mean_value_weights(const SurfaceOperator& op) {
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(6 * op.F.rows());
  for (int f = 0; f < op.F.rows(); ++f)
    for (int i = 0; i < 3; ++i) {
      const int u = op.F(f, i), v = op.F(f, (i + 1) % 3), w = op.F(f, (i + 2) % 3);
      const Vector3d ev = op.V.row(v) - op.V.row(u), ew = op.V.row(w) - op.V.row(u);
      const double tan_half = ev.cross(ew).norm() / (ev.norm() * ew.norm() + ev.dot(ew));
      triplets.emplace_back(u, v, tan_half / ev.norm());
      triplets.emplace_back(u, w, tan_half / ew.norm());
    }
  Eigen::SparseMatrix<double> W(op.V.rows(), op.V.rows());
  W.setFromTriplets(triplets.begin(), triplets.end());
  return W;
}

// Tutte embedding of the surface minus the face: its corners fixed at the face's own planar
// layout, every other vertex the mean-value average of its neighbours. A convex boundary and
// positive weights make the planar map an embedding: no triangle folds (Tutte 1963, Floater 2003).
Plane tutte_plane(const SurfaceOperator& op, int face) {
  const int n = static_cast<int>(op.V.rows());
  const Vector3d A = corner(op, face, 0), B = corner(op, face, 1), C = corner(op, face, 2);
  const double ab = (B - A).norm();
  const double theta = (C - A).dot(B - A) / (ab * ab);
  const double h = (C - (A + theta * (B - A))).norm();
  Plane fixed = Plane::Zero(n, 2);
  std::vector<char> is_fixed(n, 0);
  fixed.row(op.F(face, 0)) << 0, 0;
  fixed.row(op.F(face, 1)) << ab, 0;
  fixed.row(op.F(face, 2)) << theta * ab, h;
  for (int i = 0; i < 3; ++i) is_fixed[op.F(face, i)] = 1;

  const Eigen::SparseMatrix<double, Eigen::RowMajor> W = mean_value_weights(op);
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(W.nonZeros() + n);
  Plane rhs = Plane::Zero(n, 2);
  for (int u = 0; u < n; ++u) {
    if (is_fixed[u]) {
      triplets.emplace_back(u, u, 1);
      rhs.row(u) = fixed.row(u);
      continue;
    }
    double total = 0;
    for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator it(W, u); it; ++it) {
      triplets.emplace_back(u, it.col(), -it.value());
      total += it.value();
    }
    triplets.emplace_back(u, u, total);
  }
  Eigen::SparseMatrix<double> M(n, n);
  M.setFromTriplets(triplets.begin(), triplets.end());
  Eigen::SparseLU<Eigen::SparseMatrix<double>> lu(M);
  if (lu.info() != Eigen::Success) throw std::runtime_error("sphere_map: LU factorization of the Tutte system failed");
  return lu.solve(rhs);
}

// Σ of the signed areas of the planar triangles other than the puncture.
double signed_area(const Plane& z, const RowMatrixX3i& F, int puncture) {
  double area = 0;
  for (int f = 0; f < F.rows(); ++f) {
    if (f == puncture) continue;
    const Eigen::Vector2d a = z.row(F(f, 0)), b = z.row(F(f, 1)), c = z.row(F(f, 2));
    const Eigen::Vector2d ab = b - a, ac = c - a;
    area += 0.5 * (ab.x() * ac.y() - ab.y() * ac.x());
  }
  return area;
}

// Makes the planar map orientation-preserving (conjugating z if needed), centres and scales it
// (mass-weighted mean to 0, mass-weighted RMS radius to 1), maps it onto S² by the inverse
// stereographic projection z ↦ (2 Re z, 2 Im z, 1 - |z|²) / (1 + |z|²) (orientation-preserving
// for the outward normal; the puncture, z = ∞, goes to the south pole), then Möbius-centres it.
RowMatrixX3d sphere_from_plane(const SurfaceOperator& op, Plane z, int puncture) {
  if (signed_area(z, op.F, puncture) < 0) z.col(1) = -z.col(1);
  const double total = op.mass.sum();
  const Eigen::RowVector2d mean = (z.transpose() * op.mass).transpose() / total;
  z.rowwise() -= mean;
  z /= std::sqrt(z.rowwise().squaredNorm().dot(op.mass) / total);
  RowMatrixX3d X(z.rows(), 3);
  for (int u = 0; u < z.rows(); ++u) {
    const double r2 = z.row(u).squaredNorm();
    X.row(u) << 2 * z(u, 0), 2 * z(u, 1), 1 - r2;
    X.row(u) /= 1 + r2;
  }
  X.rowwise().normalize();
  mobius_centering(X, op.mass);
  return X;
}

}  // namespace

RowMatrixX3d punctured_conformal_map(const SurfaceOperator& op) {
  const std::vector<int> candidates = puncture_candidates(op, kPunctureCandidates);
  RowMatrixX3d best;
  int best_folds = -1;
  auto consider = [&](RowMatrixX3d X) {
    const int folds = static_cast<int>(folded_faces(op.F, X).size());
    if (best_folds < 0 || folds < best_folds) {
      best = std::move(X);
      best_folds = folds;
    }
    return folds == 0;
  };
  for (const int face : candidates)
    if (consider(sphere_from_plane(op, linear_conformal_plane(op, face), face))) return best;
  consider(sphere_from_plane(op, tutte_plane(op, candidates.front()), candidates.front()));
  return best;
}

}  // namespace ballmap::sphere
