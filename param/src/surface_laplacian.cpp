// SPDX-License-Identifier: GPL-3.0-or-later
#include "surface_laplacian.h"

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Geometry>


namespace ballmap::sphere {

namespace {

using Eigen::Vector3d;

void check_closed_genus0(const SurfaceMesh& surface) {
  const long nv = static_cast<long>(surface.n_vertices());
  const long ne = static_cast<long>(surface.n_edges());
  const long nf = static_cast<long>(surface.n_faces());
  if (nv < 4 || nf < 4) throw std::invalid_argument("sphere_map: surface has fewer than 4 vertices or faces");
  for (const auto h : surface.halfedges())
    if (surface.is_boundary(h))
      throw std::invalid_argument("sphere_map: surface is not closed (boundary edge at vertex " +
                                  std::to_string(surface.from_vertex_handle(h).idx()) + ")");
  for (const auto v : surface.vertices())
    if (surface.is_isolated(v))
      throw std::invalid_argument("sphere_map: vertex " + std::to_string(v.idx()) + " is in no triangle");
  std::vector<char> seen(nv, 0);
  std::vector<int> stack{0};
  seen[0] = 1;
  long reached = 1;
  while (!stack.empty()) {
    const auto v = SurfaceMesh::VertexHandle(stack.back());
    stack.pop_back();
    for (const auto w : surface.vv_range(v))
      if (!seen[w.idx()]) {
        seen[w.idx()] = 1;
        ++reached;
        stack.push_back(w.idx());
      }
  }
  if (reached != nv) throw std::invalid_argument("sphere_map: surface is not connected");
  if (nv - ne + nf != 2)
    throw std::invalid_argument("sphere_map: surface is not genus 0 (V - E + F = " +
                                std::to_string(nv - ne + nf) + ", not 2)");
}

RowMatrixX3d vertex_positions(const SurfaceMesh& surface) {
  RowMatrixX3d V(static_cast<int>(surface.n_vertices()), 3);
  for (const auto v : surface.vertices()) {
    const auto p = surface.point(v);
    V.row(v.idx()) << p[0], p[1], p[2];
  }
  return V;
}

RowMatrixX3i triangles(const SurfaceMesh& surface) {
  RowMatrixX3i F(static_cast<int>(surface.n_faces()), 3);
  for (const auto f : surface.faces()) {
    int i = 0;
    for (const auto v : surface.fv_range(f)) F(f.idx(), i++) = v.idx();
  }
  return F;
}

double triangle_area(const RowMatrixX3d& V, const RowMatrixX3i& F, int f) {
  const Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
  return 0.5 * (b - a).cross(c - a).norm();
}

Eigen::VectorXd vertex_masses(const RowMatrixX3d& V, const RowMatrixX3i& F) {
  Eigen::VectorXd mass = Eigen::VectorXd::Zero(V.rows());
  for (int f = 0; f < F.rows(); ++f) {
    const double area = triangle_area(V, F, f);
    if (!(area > 0)) throw std::invalid_argument("sphere_map: triangle " + std::to_string(f) + " has zero area");
    for (int i = 0; i < 3; ++i) mass(F(f, i)) += area / 3;
  }
  return mass;
}

double max_abs_row_sum_off_diagonal(const Eigen::SparseMatrix<double>& K) {
  Eigen::VectorXd degree = Eigen::VectorXd::Zero(K.rows());
  for (int j = 0; j < K.outerSize(); ++j)
    for (Eigen::SparseMatrix<double>::InnerIterator it(K, j); it; ++it)
      if (it.row() != it.col()) degree(it.row()) += std::abs(it.value());
  return degree.maxCoeff();
}

}  // namespace

Eigen::SparseMatrix<double> surface_cotangent_laplacian(const RowMatrixX3d& V, const RowMatrixX3i& F) {
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(12 * F.rows());
  for (int f = 0; f < F.rows(); ++f)
    for (int corner = 0; corner < 3; ++corner) {
      // The angle at w = F(f, corner) is opposite the edge {u, v} (eq. 4).
      const int w = F(f, corner), u = F(f, (corner + 1) % 3), v = F(f, (corner + 2) % 3);
      const Vector3d eu = V.row(u) - V.row(w), ev = V.row(v) - V.row(w);
      const double cot = eu.dot(ev) / eu.cross(ev).norm();
      triplets.emplace_back(u, v, cot);
      triplets.emplace_back(v, u, cot);
      triplets.emplace_back(u, u, -cot);
      triplets.emplace_back(v, v, -cot);
    }
  Eigen::SparseMatrix<double> K(V.rows(), V.rows());
  K.setFromTriplets(triplets.begin(), triplets.end());
  return K;
}

SurfaceOperator surface_operator(const SurfaceMesh& surface) {
  check_closed_genus0(surface);
  SurfaceOperator op;
  op.V = vertex_positions(surface);
  op.F = triangles(surface);
  op.mass = vertex_masses(op.V, op.F);
  op.K = surface_cotangent_laplacian(op.V, op.F);
  op.max_weighted_degree = max_abs_row_sum_off_diagonal(op.K);
  return op;
}

double harmonic_energy(const Eigen::SparseMatrix<double>& K, const RowMatrixX3d& f) {
  return harmonic_energy(f, K * f);
}

double harmonic_energy(const RowMatrixX3d& f, const RowMatrixX3d& laplacian) {
  return -0.5 * (f.array() * laplacian.array()).sum();
}

RowMatrixX3d tangential_part(const RowMatrixX3d& laplacian, const RowMatrixX3d& f) {
  // Eq. 6 as printed calls Δf - ⟨Δf, f⟩f the *normal* component and eq. 7 the remainder the
  // tangential one; it is the other way round: Δf - ⟨Δf, f⟩f is orthogonal to f, hence
  // tangent to S² at f, and it is the part that vanishes for a harmonic map (eq. 8).
  return laplacian - (laplacian.array() * f.array()).rowwise().sum().matrix().asDiagonal() * f;
}

}  // namespace ballmap::sphere
