// SPDX-License-Identifier: GPL-3.0-or-later
// The MFEM oracle for ballmap's MFEM NURBS export: a file written by write_mfem_nurbs, loaded by
// MFEM itself, compared point by point with the spline it was written from; MFEM's Jacobian after
// uniform refinements; a Poisson solve in MFEM's isogeometric space.
#pragma once

#include <string>
#include <vector>

#include "ballmap/core/multipatch.h"

namespace mfem {
class Mesh;
}

namespace ballmap::mfem_oracle {

// An MFEM NURBS mesh read from `path` as MFEM's own programs read it (mfem::Mesh(path, 1, 1)).
// Throws std::runtime_error if MFEM reads no NURBS mesh (with nodes) from it.
mfem::Mesh load(const std::string& path);

struct GeometryComparison {
  double max_distance = 0;  // max |x_MFEM - x_ours| over all points
  double diagonal = 0;      // of the bounding box of the points (ours)
  std::vector<long> points_per_patch;
};

// Evaluates every element of `mesh` (read from a file written from mp; MFEM patch p is
// mp.patches[p]) at the n³ reference points ξ = (a, b, c)/(n-1), a, b, c = 0..n-1, with MFEM's
// element transformation, and mp.patches[p] at the same parameters: u = (1-ξ) t_i + ξ t_{i+1} on
// the element's knot span [t_i, t_{i+1}] in MFEM (NURBSFiniteElement::KnotVectors, GetIJK), per
// direction. Throws std::invalid_argument if n < 2 or the patch counts differ.
GeometryComparison compare_geometry(mfem::Mesh& mesh, const Multipatch& mp, int n);

struct JacobianRange {
  double min_det = 0;     // det of MFEM's Jacobian with respect to its reference cube
  double min_scaled = 0;  // det J / (|J e_0| |J e_1| |J e_2|)
  long points = 0;
  int elements = 0;
};

// The Jacobian of MFEM's element transformations at the Gauss points of each element (p+1 per
// direction for degree p) and, if n >= 2, at its n³ reference points ξ = (a, b, c)/(n-1).
JacobianRange jacobian_range(mfem::Mesh& mesh, int n);

struct PoissonResult {
  int dofs = 0;
  int iterations = 0;
  bool converged = false;
  double l2_error = 0;     // ||u_h - u||_L2
  double l2_relative = 0;  // ||u_h - u||_L2 / ||u||_L2
};

// Solves -Δu = f in MFEM on `mesh` with its own NURBS space (isoparametric, as MFEM's example 1),
// u = sin(X + 0.3) sin(2Y + 0.2) sin(1.5Z + 0.1) in the coordinates X = (x - c)/r of the bounding
// box (centre c, half diagonal r); u = its L2 projection on the boundary dofs; PCG with a
// Gauss-Seidel preconditioner to a relative residual of 1e-12; p + 1 Gauss points per direction
// for the integrals, 2p + 3 for the error.
PoissonResult solve_poisson(mfem::Mesh& mesh);

}  // namespace ballmap::mfem_oracle
