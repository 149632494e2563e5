// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/core/normalize.h"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "ballmap/core/geometry.h"

namespace ballmap {

RowMatrixX3d Normalization::to_normalized(const RowMatrixX3d& V) const {
  return (V.rowwise() - center.transpose()) * scale;
}

RowMatrixX3d Normalization::to_input(const RowMatrixX3d& V) const {
  return (V / scale).rowwise() + center.transpose();
}

Normalization normalization_for(const TetMesh& mesh) {
  const double volume = total_volume(mesh);
  if (!(volume > 0)) throw std::invalid_argument("normalization: the mesh's total volume is not positive");
  Normalization n;
  n.center = volume_centroid(mesh);
  n.scale = std::cbrt(4.0 * std::numbers::pi / 3.0 / volume);
  return n;
}

TetMesh normalized(const TetMesh& mesh, Normalization* transform) {
  const Normalization n = normalization_for(mesh);
  if (transform) *transform = n;
  return TetMesh{n.to_normalized(mesh.V), mesh.T};
}

}  // namespace ballmap
