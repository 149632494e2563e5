// SPDX-License-Identifier: GPL-3.0-or-later
// A proof that det J > 0 on every element of a spline volume, not only at sample points: det J is a
// polynomial there, and its Bernstein coefficients (from its values at jacobian_nodes) bound it below.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "ballmap/core/multipatch.h"

namespace ballmap {

struct JacobianCertificate {
  long elements = 0;
  long certified = 0;  // elements with det J > 0 proved everywhere on them
  long negative = 0;   // elements with det J <= 0 at a node of theirs or of a subdivision of them
  long uncertain = 0;  // neither, after the deepest subdivision
  // A lower bound of det J over every patch: the smallest Bernstein coefficient of the boxes examined.
  double lower_bound = 0;
  // The smallest det J at the nodes examined, and where it is.
  double min_det = 0;
  int min_patch = 0;
  Eigen::Vector3d min_uvw = Eigen::Vector3d::Zero();
  // Per negative element (patch, then element order): its patch and a node with det J <= 0 (the
  // smallest of its box): where untangle_spline can look (its extra_points).
  std::vector<PatchPoint> negative_points;
  bool positive() const { return elements > 0 && certified == elements; }
};

// On an element of degrees (p_0, p_1, p_2), det J is a tensor-product polynomial of degree
// q_d = 3p_d - 1 in direction d (column d of J has degree p_d - 1 in ξ_d and p_e in the others).
// Its values at the (q_0+1)(q_1+1)(q_2+1) Chebyshev–Lobatto nodes of the element (jacobian_nodes)
// determine its Bernstein coefficients b (the inverse Bernstein–Vandermonde matrix per direction),
// and det J >= min b on the element (convex hull property). An element is certified if
// min b > 10⁻¹² ‖V⁻¹‖∞³ max |J_u||J_v||J_w| over its nodes (far above the rounding of the
// evaluation and the transform), negative if det J <= 0 at a node, else it is split into 8 boxes
// (the same test on each, depth first, up to max_depth times and 512 boxes per element) and
// uncertain if a box at depth max_depth, or a box beyond the 512th, is neither (on fits of real
// models depth 0 leaves ~1 % of the elements uncertain and depths 5–6 none). Elements run in
// parallel; the result does not depend on the scheduling. Throws std::invalid_argument if mp has
// no patch or max_depth < 0.
JacobianCertificate certify_jacobian(const Multipatch& mp, int max_depth = 8);

}  // namespace ballmap
