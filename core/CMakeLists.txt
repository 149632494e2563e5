# SPDX-License-Identifier: GPL-3.0-or-later
# core/: TetMesh, boundary, geometry, input checks (Eigen, OpenMesh; CGAL kernel for exact orientation),
# and the B-spline volume types (basis, tensor-product volume, multipatch) that io/ and fit/ share.
add_library(ballmap_core STATIC
  src/boundary.cpp
  src/geometry.cpp
  src/normalize.cpp
  src/orientation.cpp
  src/topology.cpp
  src/check.cpp
  src/summary.cpp
  src/distortion.cpp
  src/bspline_basis.cpp
  src/tensor_volume.cpp
  src/multipatch.cpp
)
target_include_directories(ballmap_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ballmap_core PUBLIC Eigen3::Eigen OpenMeshCore PRIVATE CGAL::CGAL)

# The Ceres callback that ends the untanglers' solves (flipfix, fit) at a work limit: header-only, a
# target of its own so that ballmap_core does not need Ceres.
add_library(ballmap_work_limit INTERFACE)
target_include_directories(ballmap_work_limit INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/ceres/include)
target_link_libraries(ballmap_work_limit INTERFACE Ceres::ceres)
