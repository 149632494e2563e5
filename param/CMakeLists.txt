# SPDX-License-Identifier: GPL-3.0-or-later
# param/: sphere map (Alg. 1), harmonic map (Alg. 2), OMT on the ball (Alg. 3), their composition (Alg. 4).
add_library(ballmap_param STATIC
  # exact power cell ∩ unit ball
  src/ball_cell.cpp
  src/clipped_disk.cpp
  src/convex_polyhedron.cpp
  # spherical harmonic map
  src/sphere_map.cpp
  src/surface_laplacian.cpp
  src/mobius_centering.cpp
  src/sphere_map_conformal.cpp
  src/sphere_map_diffusion.cpp
  src/sphere_map_progressive.cpp
  # volumetric harmonic map
  src/harmonic_map.cpp
  # semi-discrete OMT (power_diagram.cpp is the one CGAL-heavy unit)
  src/omt.cpp
  src/incomplete_cholesky.cpp
  src/power_diagram.cpp
  # the volume-preserving map
  src/volume_param.cpp
)
target_include_directories(ballmap_param PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ballmap_param PUBLIC ballmap_core Eigen3::Eigen)
# CHOLMOD: the sparse Cholesky factorizations of the Laplace systems.
target_link_libraries(ballmap_param PRIVATE CHOLMOD CGAL::CGAL TBB::tbb)
