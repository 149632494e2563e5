# SPDX-License-Identifier: GPL-3.0-or-later
# fit/: B-spline machinery (basis, tensor-product volumes, multipatch topology), the cubed-sphere
# layouts of the unit ball, and G+Smo XML input/output.
add_library(ballmap_fit STATIC
  src/bspline_basis.cpp
  src/tensor_volume.cpp
  src/multipatch.cpp
  src/gauss_legendre.cpp
  src/interpolate.cpp
  src/jacobian_stats.cpp
  src/cubed_sphere.cpp
  src/gismo_xml.cpp
)
target_include_directories(ballmap_fit PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# core: UnionFind, and InputError for bad input files; libxml2 parses G+Smo XML.
find_package(LibXml2 REQUIRED)
target_link_libraries(ballmap_fit PUBLIC Eigen3::Eigen ballmap_core PRIVATE LibXml2::LibXml2)
