# SPDX-License-Identifier: GPL-3.0-or-later
# app/: the ballmap command line.
add_executable(ballmap main.cpp commands.cpp summary_json.cpp map_command.cpp map_report.cpp fit_command.cpp)
target_include_directories(ballmap PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ballmap PRIVATE ballmap_core ballmap_io ballmap_param ballmap_flipfix ballmap_fit ballmap_examples CLI11::CLI11 nlohmann_json::nlohmann_json TBB::tbb)
target_compile_definitions(ballmap PRIVATE BALLMAP_VERSION="${PROJECT_VERSION}")
