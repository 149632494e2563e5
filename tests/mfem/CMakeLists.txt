# SPDX-License-Identifier: GPL-3.0-or-later
# MFEM as the oracle of the MFEM NURBS export: built only where MFEM is found (an install given by
# -DBALLMAP_MFEM_DIR=<prefix>, else find_package(MFEM)); without it the test mfem_oracle is
# registered as skipped.
set(BALLMAP_MFEM_DIR "" CACHE PATH "Install prefix of a serial MFEM to check the MFEM NURBS export against")
if(BALLMAP_MFEM_DIR)
  find_package(MFEM CONFIG REQUIRED PATHS "${BALLMAP_MFEM_DIR}" NO_DEFAULT_PATH)
else()
  find_package(MFEM CONFIG QUIET)
endif()

if(NOT MFEM_FOUND)
  message(STATUS "MFEM not found (give -DBALLMAP_MFEM_DIR=<prefix>): the MFEM oracle test mfem_oracle is skipped")
  add_test(NAME mfem_oracle COMMAND ${CMAKE_COMMAND} -E echo
           "mfem_oracle skipped: MFEM not found (configure with -DBALLMAP_MFEM_DIR=<MFEM install prefix>)")
  set_tests_properties(mfem_oracle PROPERTIES SKIP_REGULAR_EXPRESSION "mfem_oracle skipped")
  return()
endif()
if(MFEM_USE_MPI)
  message(FATAL_ERROR "MFEM at ${MFEM_DIR} is built with MPI; the MFEM oracle wants a serial MFEM")
endif()
message(STATUS "MFEM ${MFEM_VERSION} found at ${MFEM_DIR}: building the MFEM oracle")

add_library(ballmap_mfem_oracle STATIC mfem_oracle.cpp)
target_include_directories(ballmap_mfem_oracle PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ballmap_mfem_oracle PUBLIC ballmap_fit mfem)

ballmap_gtest(test_mfem_oracle "ballmap_fit;ballmap_io;ballmap_mfem_oracle" test_mfem_oracle.cpp)

# For bench/mfem_check.py: one written MFEM file against the G+Smo XML of the same spline.
add_executable(ballmap_mfem_check ballmap_mfem_check.cpp)
target_link_libraries(ballmap_mfem_check PRIVATE ballmap_io ballmap_mfem_oracle)
