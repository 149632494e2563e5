// SPDX-License-Identifier: GPL-3.0-or-later
// Global numbering of the C0 isoparametric B-spline space on a Multipatch (the basis functions of
// all patches with those of matching interface control points identified), and interface points.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "ballmap/core/multipatch.h"

namespace ballmap {

struct MultipatchDofs {
  std::vector<std::vector<int>> global;  // global[patch][control index] -> global function index
  int count = 0;                         // number of global functions
  std::vector<bool> on_boundary;         // count entries: the function lives on a boundary side
};

// Identifies, for every interface, the basis function of control point (i,j,k) on the first side
// with that of its partner on the second side given by the interface's direction map and
// orientations (transitively, so edge and corner functions shared by several patches become one).
// The topology is used rather than coincidence of control points: h-refinement of two sides with
// reversed orientation computes their new control points in a different order, so they agree only
// to rounding, and distinct control points may coincide on degenerate geometries. Global indices
// follow the first occurrence in (patch, control index) order. Throws std::invalid_argument if an
// interface's sides have different numbers of control points along corresponding directions
// (the patches were refined differently).
MultipatchDofs number_dofs(const Multipatch& mp);

// The parameter point of f.second's patch that corresponds to uvw (a point of f.first's side, in
// its patch's parameter domain): through the direction map and orientations in normalized
// parameters, with the normal coordinate put exactly on f.second's side.
Eigen::Vector3d interface_partner_point(const Multipatch& mp, const Interface& f, const Eigen::Vector3d& uvw);

}  // namespace ballmap
