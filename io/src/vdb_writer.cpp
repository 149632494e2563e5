// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/io/vdb_writer.h"

#include <cmath>
#include <ostream>
#include <stdexcept>

#include <openvdb/io/Stream.h>
#include <openvdb/openvdb.h>

#include "ballmap/io/atomic_write.h"

namespace ballmap {

void write_vdb_vector_grid(const std::string& path, const std::string& grid_name, const SampledVectorField& field) {
  const auto& n = field.dims;
  if (n[0] < 1 || n[1] < 1 || n[2] < 1)
    throw std::invalid_argument(path + ": grid dimensions " + std::to_string(n[0]) + " x " + std::to_string(n[1]) +
                                " x " + std::to_string(n[2]) + " are not all >= 1");
  if (!(field.voxel_size > 0) || !std::isfinite(field.voxel_size))
    throw std::invalid_argument(path + ": voxel size " + std::to_string(field.voxel_size) + " is not positive");
  const size_t count = static_cast<size_t>(n[0]) * n[1] * n[2];
  if (field.values.size() != count || field.active.size() != count)
    throw std::invalid_argument(path + ": " + std::to_string(field.values.size()) + " values and " +
                                std::to_string(field.active.size()) + " active flags for " + std::to_string(count) +
                                " grid nodes");
  openvdb::initialize();
  openvdb::Vec3DGrid::Ptr grid = openvdb::Vec3DGrid::create(openvdb::Vec3d(0, 0, 0));
  grid->setName(grid_name);
  grid->setVectorType(openvdb::VEC_CONTRAVARIANT_ABSOLUTE);
  openvdb::math::Transform::Ptr transform = openvdb::math::Transform::createLinearTransform(field.voxel_size);
  transform->postTranslate(openvdb::Vec3d(field.origin.x(), field.origin.y(), field.origin.z()));
  grid->setTransform(transform);
  openvdb::Vec3DGrid::Accessor voxels = grid->getAccessor();
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i) {
        const size_t s = i + static_cast<size_t>(n[0]) * (j + static_cast<size_t>(n[1]) * k);
        if (!field.active[s]) continue;
        const Eigen::Vector3d& v = field.values[s];
        voxels.setValue(openvdb::Coord(i, j, k), openvdb::Vec3d(v.x(), v.y(), v.z()));
      }
  openvdb::GridPtrVec grids{grid};
  write_atomically(path, [&](std::ostream& out) { openvdb::io::Stream(out).write(grids); });
}

}  // namespace ballmap
