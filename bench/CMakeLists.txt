# SPDX-License-Identifier: GPL-3.0-or-later
# bench/: micro-benchmarks (built with the project) and the model benchmarks run by `make bench`.
add_executable(bench_ball_cell bench_ball_cell.cpp)
target_link_libraries(bench_ball_cell PRIVATE ballmap_param)
add_executable(bench_omt bench_omt.cpp)
target_link_libraries(bench_omt PRIVATE ballmap_param ballmap_io)
