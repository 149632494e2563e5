// SPDX-License-Identifier: GPL-3.0-or-later
// Element-by-element Gauss quadrature on a B-spline volume: the 1D basis tabulated once per
// direction, then an element's geometry, a spline field or all its functions at every node.
#pragma once

#include <array>
#include <vector>

#include <Eigen/Core>

#include "ballmap/core/tensor_volume.h"

namespace ballmap {

// The n_d-point Gauss rule on every element (non-empty knot span) of each direction of V, with the
// values and first derivatives of the p_d+1 functions nonzero on the element at its nodes.
struct VolumeQuadrature {
  struct Direction {
    int degree = 0, points = 0;
    std::vector<int> span;                   // per element: the knot span (its functions span-p..span)
    std::vector<double> weights;             // [e·points + q]
    std::vector<double> values, derivatives;  // [(e·points + q)·(p+1) + i]: N_{span-p+i} and N'
    int elements() const { return static_cast<int>(span.size()); }
  };
  std::array<Direction, 3> directions;

  // points[d] >= 1 Gauss points per element in direction d.
  VolumeQuadrature(const TensorVolume& V, const std::array<int, 3>& points);
  int elements(int d) const { return directions[d].elements(); }
  int element_count() const { return elements(0) * elements(1) * elements(2); }
  // Element e counted u fastest, then v, then w.
  std::array<int, 3> element(int e) const { return {e % elements(0), e / elements(0) % elements(1), e / (elements(0) * elements(1))}; }
};

// The geometry at one element's nq = Π n_d Gauss points (u fastest) and its nl = Π(p_d+1)
// functions (u fastest), by sum factorization over the tensor-product basis.
struct ElementGeometry {
  std::vector<int> local;                    // nl control indices of V
  Eigen::VectorXd dx;                        // nq: Gauss weight · |det J|
  Eigen::Matrix3Xd points;                   // 3 by nq: x at the nodes
  std::vector<Eigen::Matrix3d> inverse_jacobians;  // nq: J^{-1} (J must be invertible)
};

// Fills `out` for element e of V (reusing its storage).
void element_geometry(const TensorVolume& V, const VolumeQuadrature& Q, const std::array<int, 3>& e, ElementGeometry& out);

// u_h = Σ_a c_a N_a over element e's functions (c: nl, in ElementGeometry::local's order) at the
// nodes: values (nq) and physical gradients (3 by nq), by sum factorization.
void element_field(const VolumeQuadrature& Q, const std::array<int, 3>& e, const ElementGeometry& g, const Eigen::VectorXd& c,
                   Eigen::VectorXd& values, Eigen::Matrix3Xd& gradients);

// The geometry and all functions' values and physical gradients at one element's nodes.
struct ElementPoints : ElementGeometry {
  Eigen::MatrixXd values;     // nl by nq: N_a at node q
  Eigen::MatrixXd gradients;  // 3nq by nl: rows 3q..3q+2 are ∇_x N_a at node q
};

// Fills `out` for element e of V (reusing its storage).
void element_points(const TensorVolume& V, const VolumeQuadrature& Q, const std::array<int, 3>& e, ElementPoints& out);

}  // namespace ballmap
