# SPDX-License-Identifier: GPL-3.0-or-later
# io/: every file format in and out, surface and implicit-shape tetrahedralization (CGAL Mesh_3).
add_library(ballmap_io STATIC
  src/mesh_io.cpp
  src/text_reader.cpp
  src/atomic_write.cpp
  # pictures and animations
  src/svg_histogram.cpp
  src/morph.cpp
  # Medit, Gmsh, TetGen
  src/medit.cpp
  src/gmsh.cpp
  src/tetgen.cpp
  # VTK
  src/vtk_legacy.cpp
  src/vtu.cpp
  src/base64.cpp
  src/xml_scan.cpp
  src/vtk_common.cpp
  # G+Smo XML (multipatch B-spline volumes of fit/), on the same XML scanner
  src/gismo_xml.cpp
  # spline exports: MFEM NURBS mesh, ParaView .vts/.pvd, JSON, OpenVDB
  src/mfem_nurbs.cpp
  src/spline_vts.cpp
  src/spline_json.cpp
  src/vdb_writer.cpp
  # Mesh_3 (CGAL-heavy: keep to these translation units)
  src/surface_mesher.cpp
  src/implicit_mesher.cpp
)
target_include_directories(ballmap_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# core: also the Multipatch type of the spline formats.
target_link_libraries(ballmap_io PUBLIC ballmap_core PRIVATE CGAL::CGAL OpenMeshCore ZLIB::ZLIB TBB::tbb)
# the spline exports: JSON and OpenVDB grids.
target_link_libraries(ballmap_io PRIVATE nlohmann_json::nlohmann_json OpenVDB::openvdb)
