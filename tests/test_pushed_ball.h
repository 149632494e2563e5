// SPDX-License-Identifier: GPL-3.0-or-later
// The exact seven-patch ball with one inner-cube control point pushed along u: a still valid,
// nearly collapsed or folded spline, as the push grows, for the quality and repair tests.
#pragma once

#include "ballmap/fit/cubed_sphere.h"

namespace ballmap {

// cubed_sphere_ball(3, elements) with inner-cube control point (i, i, i) moved t times its
// distance to (i + 1, i, i).
inline Multipatch pushed_ball(int elements, int i, double t) {
  Multipatch fit = cubed_sphere_ball(3, elements);
  TensorVolume& cube = fit.patches[0];
  const Eigen::RowVector3d step = cube.control.row(cube.index(i + 1, i, i)) - cube.control.row(cube.index(i, i, i));
  cube.control.row(cube.index(i, i, i)) += t * step;
  return fit;
}

}  // namespace ballmap
