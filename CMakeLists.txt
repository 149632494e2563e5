# SPDX-License-Identifier: GPL-3.0-or-later
# ballmap: volume-preserving maps of tet meshes onto the unit ball, for IGA preprocessing.
cmake_minimum_required(VERSION 3.20)
project(ballmap VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Every dependency comes from Debian 12 packages (scripts/deps.sh installs them).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(CGAL REQUIRED)
# CGAL ships a FindOpenMesh module that would shadow OpenMesh's own package config.
find_package(OpenMesh CONFIG REQUIRED)
list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)
find_package(OpenVDB REQUIRED)
find_package(Ceres REQUIRED)
find_package(TBB REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(ZLIB REQUIRED)
find_package(GTest REQUIRED)
# CHOLMOD (SuiteSparse) for the sparse Cholesky solves of the Laplace and Newton systems;
# Debian 12's libsuitesparse-dev ships no CMake package, so find it by hand.
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
add_library(CHOLMOD INTERFACE IMPORTED)
target_include_directories(CHOLMOD INTERFACE ${CHOLMOD_INCLUDE_DIR})
target_link_libraries(CHOLMOD INTERFACE ${CHOLMOD_LIBRARY})

add_compile_options(-Wall -Wextra -Wno-unused-parameter)

add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(param)
add_subdirectory(flipfix)
add_subdirectory(fit)
add_subdirectory(examples)
add_subdirectory(app)
add_subdirectory(bench)

# Our own switch: a dependency's package config sets BUILD_TESTING OFF in the cache.
option(BALLMAP_TESTS "Build the tests" ON)
if(BALLMAP_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
