# SPDX-License-Identifier: GPL-3.0-or-later
# tests/: GoogleTest unit and pipeline tests, and third-party reader cross-checks, run by ctest.
include(GoogleTest)

# Real models live beside the clone in ../shared/data; tests that need them skip when absent.
get_filename_component(BALLMAP_SHARED_DATA "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)

# ballmap_test(NAME SOURCES...): a GoogleTest program linked with every library.
# ballmap_core_test(NAME SOURCES...): one that needs core/ only.
function(ballmap_gtest name libs)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE ${libs} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE BALLMAP_SHARED_DATA="${BALLMAP_SHARED_DATA}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()
function(ballmap_test name)
  ballmap_gtest(${name} "ballmap_core;ballmap_io;ballmap_param;ballmap_flipfix;ballmap_examples" ${ARGN})
endfunction()
function(ballmap_core_test name)
  ballmap_gtest(${name} ballmap_core ${ARGN})
endfunction()
# ballmap_fit_test(NAME SOURCES...): one that needs fit/ only.
function(ballmap_fit_test name)
  ballmap_gtest(${name} ballmap_fit ${ARGN})
endfunction()

ballmap_core_test(test_geometry test_geometry.cpp)
ballmap_core_test(test_boundary test_boundary.cpp)
ballmap_core_test(test_check test_check.cpp)
ballmap_core_test(test_distortion test_distortion.cpp)
ballmap_test(test_shared_data test_shared_data.cpp)
ballmap_test(test_meshing test_meshing.cpp)
ballmap_test(test_io_medit_gmsh_tetgen test_io_medit_gmsh_tetgen.cpp)
ballmap_test(test_sphere_map test_sphere_map.cpp)
ballmap_test(test_harmonic_map test_harmonic_map.cpp)
ballmap_test(test_ball_cell test_ball_cell.cpp)
ballmap_test(test_omt test_omt.cpp)
# The OMT's preconditioner is internal to param/.
ballmap_test(test_incomplete_cholesky test_incomplete_cholesky.cpp)
target_include_directories(test_incomplete_cholesky PRIVATE ${PROJECT_SOURCE_DIR}/param/src)
ballmap_test(test_volume_param test_volume_param.cpp)
ballmap_test(test_flipfix test_flipfix.cpp)
target_link_libraries(test_volume_param PRIVATE TBB::tbb)
target_link_libraries(test_flipfix PRIVATE TBB::tbb)
ballmap_test(test_svg_histogram_morph test_svg_histogram_morph.cpp)

# B-spline volumes (fit/).
ballmap_fit_test(test_bspline_basis test_bspline_basis.cpp)
ballmap_fit_test(test_bspline_volume test_bspline_volume.cpp)
ballmap_fit_test(test_bspline_multipatch test_bspline_multipatch.cpp)
ballmap_fit_test(test_cubed_sphere test_cubed_sphere.cpp)
ballmap_fit_test(test_ball_locator test_ball_locator.cpp)
ballmap_fit_test(test_jacobian_certificate test_jacobian_certificate.cpp)
ballmap_fit_test(test_jacobian_stats test_jacobian_stats.cpp)
ballmap_fit_test(test_spline_fit test_spline_fit.cpp)
ballmap_fit_test(test_iga_poisson test_iga_poisson.cpp)
ballmap_fit_test(test_boundary_error test_boundary_error.cpp)
ballmap_fit_test(test_boundary_refinement test_boundary_refinement.cpp)
ballmap_fit_test(test_spline_untangle test_spline_untangle.cpp)
ballmap_fit_test(test_surface_fit test_surface_fit.cpp)
ballmap_fit_test(test_fit_spline test_fit_spline.cpp)
target_link_libraries(test_iga_poisson PRIVATE TBB::tbb)
# G+Smo XML lives in io/; the tests build their splines with fit/.
ballmap_gtest(test_bspline_gismo_xml "ballmap_fit;ballmap_io" test_bspline_gismo_xml.cpp)
# MFEM NURBS mesh, ParaView, JSON and OpenVDB exports of spline volumes.
ballmap_gtest(test_io_spline_export "ballmap_fit;ballmap_io" test_io_spline_export.cpp)
target_link_libraries(test_io_spline_export PRIVATE OpenVDB::openvdb)

# VTK legacy and XML formats; zlib builds compressed .vtu test files.
ballmap_test(test_io_vtk test_io_vtk.cpp)
target_link_libraries(test_io_vtk PRIVATE ZLIB::ZLIB)
# Debian's interpreter, which has python3-meshio (a python3 earlier on PATH, e.g. pyenv's, may not).
find_program(BALLMAP_DEBIAN_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)
add_test(NAME crosscheck_vtk
         COMMAND ${BALLMAP_DEBIAN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/thirdparty/crosscheck_vtk.py
                 $<TARGET_FILE:ballmap> ${CMAKE_CURRENT_BINARY_DIR}/crosscheck_vtk)
add_test(NAME crosscheck_medit_gmsh
         COMMAND ${BALLMAP_DEBIAN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/thirdparty/crosscheck_medit_gmsh.py
                 $<TARGET_FILE:ballmap> ${CMAKE_CURRENT_BINARY_DIR}/crosscheck_medit_gmsh)
# Spline exports (.pvd/.vts, MFEM NURBS mesh) checked with Python's XML parser and numpy.
add_executable(write_spline_exports thirdparty/write_spline_exports.cpp)
target_link_libraries(write_spline_exports PRIVATE ballmap_fit ballmap_io)
add_test(NAME crosscheck_spline_exports
         COMMAND ${BALLMAP_DEBIAN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/thirdparty/crosscheck_spline_exports.py
                 $<TARGET_FILE:write_spline_exports> ${CMAKE_CURRENT_BINARY_DIR}/crosscheck_spline_exports)

# The command line as a user meets it (exit codes, messages, no partial output).
add_test(NAME cli COMMAND ${BALLMAP_DEBIAN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_cli.py $<TARGET_FILE:ballmap>
         ${CMAKE_CURRENT_BINARY_DIR}/cli ${BALLMAP_SHARED_DATA})
ballmap_test(test_stress_shapes test_stress_shapes.cpp)
ballmap_test(test_stress_map test_stress_map.cpp)

# MFEM itself as the oracle of the MFEM NURBS export (built where MFEM is found, else skipped).
add_subdirectory(mfem)
