// SPDX-License-Identifier: GPL-3.0-or-later
// OpenVDB output of a vector field sampled on a uniform grid (e.g. the inverse map ball -> solid
// on [-1,1]³), as a sparse Vec3DGrid whose samples outside the domain are inactive.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace ballmap {

// Samples at the nodes x_ijk = origin + voxel_size·(i, j, k), 0 <= i < dims[0] etc.; sample
// (i, j, k) is entry i + dims[0]·(j + dims[1]·k) of values and active. Inactive samples (e.g.
// outside the ball) carry no data.
struct SampledVectorField {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  double voxel_size = 1;
  std::array<int, 3> dims{0, 0, 0};
  std::vector<Eigen::Vector3d> values;
  std::vector<bool> active;
};

// Writes field as the single openvdb::Vec3DGrid `grid_name` of a .vdb file: voxel (i, j, k)
// holds values[...] and is active iff active[...] (background 0, inactive voxels not stored),
// with the linear transform index -> origin + voxel_size·index and vector type
// contravariant-absolute (positions). Written atomically. Throws std::invalid_argument if a
// dimension is < 1, voxel_size is not positive and finite, or values/active have not
// dims[0]·dims[1]·dims[2] entries; std::runtime_error if the file cannot be written.
void write_vdb_vector_grid(const std::string& path, const std::string& grid_name, const SampledVectorField& field);

}  // namespace ballmap
