# SPDX-License-Identifier: GPL-3.0-or-later
# examples/: the project's own example shapes (implicit solids meshed with Mesh_3).
add_library(ballmap_examples STATIC shapes.cpp)
target_include_directories(ballmap_examples PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ballmap_examples PUBLIC ballmap_io)
