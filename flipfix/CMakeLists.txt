# SPDX-License-Identifier: GPL-3.0-or-later
# flipfix/: detection and Ceres local untangling of inverted tets and folded boundary triangles.
add_library(ballmap_flipfix STATIC
  src/detection.cpp
  src/clustering.cpp
  src/region.cpp
  src/untangling_energy.cpp
  src/ball_region_manifold.cpp
  src/untangle_solver.cpp
  src/flip_repair.cpp
)
target_include_directories(ballmap_flipfix PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ballmap_flipfix PUBLIC ballmap_core Eigen3::Eigen PRIVATE Ceres::ceres ballmap_work_limit TBB::tbb)
