// SPDX-License-Identifier: GPL-3.0-or-later
// ParaView export of multipatch B-spline volumes: each patch sampled on a fine grid as a VTK XML
// StructuredGrid (.vts) with detJ, scaled_jacobian and an optional error, .pvd collections.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "ballmap/core/tet_mesh.h"
#include "ballmap/core/multipatch.h"

namespace ballmap {

struct SplineVtsOptions {
  int samples_per_element = 4;  // sample intervals per knot span and direction (>= 1)
  // When set, the point array `error` holds error(patch, uvw, x)[s] at each sample s of the patch,
  // uvw its parameters and x its spline points (in the grid's order, u fastest), e.g. the distance
  // to the map the spline approximates; called once per patch, so it can evaluate in batches.
  std::function<std::vector<double>(int patch, const RowMatrixX3d& uvw, const RowMatrixX3d& x)> error;
};


// Writes the .pvd collection `pvd_path` (STEM.pvd) of the patches STEM-patchP.vts beside it, and
// STEM-net.pvd of the control nets STEM-netP.vts (the control points as a structured grid, u
// fastest). Patch P's grid is sample_parameters() (bspline_basis.h) of its three bases (u fastest) with point data
// detJ = det J, scaled_jacobian = det J / (|J_u| |J_v| |J_w|) (0 where a column vanishes) and,
// if opts.error is set, error. Arrays are Float64, base64 with a UInt64 header, in the machine's
// byte order; every file is written atomically. Returns the paths written, the collections last.
// Throws std::invalid_argument on samples_per_element < 1 or an empty multipatch,
// std::runtime_error if a file cannot be written.
std::vector<std::string> write_spline_vts(const std::string& pvd_path, const Multipatch& mp,
                                          const SplineVtsOptions& opts = {});

}  // namespace ballmap
