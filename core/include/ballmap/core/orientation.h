// SPDX-License-Identifier: GPL-3.0-or-later
// Exact orientation predicate for tets (CGAL's filtered exact orient_3), so that
// "inverted" and "flat" are decided exactly, not by a floating-point threshold.
#pragma once

#include <Eigen/Core>

namespace ballmap {

// Sign of det[b-a, c-a, d-a], computed exactly: +1, 0 or -1.
int orient3d(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
             const Eigen::Vector3d& d);

}  // namespace ballmap
