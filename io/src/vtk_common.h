// SPDX-License-Identifier: GPL-3.0-or-later
// Shared by the VTK legacy and XML readers: numeric value types and their decoding,
// picking the tetrahedra out of a mixed cell list, and the notes on what was dropped.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "ballmap/io/mesh_file.h"

namespace ballmap::detail {

enum class Scalar { Int8, UInt8, Int16, UInt16, Int32, UInt32, Int64, UInt64, Float32, Float64 };

size_t scalar_size(Scalar type);
bool scalar_is_float(Scalar type);

// Decodes bytes.size() / scalar_size(type) values stored in the given byte order.
std::vector<double> decode_doubles(std::string_view bytes, Scalar type, bool big_endian);
// Same for an integer type; nullopt when a UInt64 value exceeds the int64 range.
std::optional<std::vector<int64_t>> decode_integers(std::string_view bytes, Scalar type,
                                                    bool big_endian);

// Cells as VTK lists them: cell i has nodes connectivity[offsets[i] .. offsets[i+1]).
struct CellList {
  std::vector<int64_t> offsets;       // #cells + 1 entries, non-decreasing, offsets[0] = 0
  std::vector<int64_t> connectivity;  // offsets.back() entries
  std::vector<int64_t> types;         // #cells VTK cell type numbers
};

struct TetSelection {
  RowMatrixX4i T;                   // the kept tets (corner nodes of quadratic ones)
  std::vector<int64_t> kept_cells;  // for each row of T, its cell number in the file
  std::vector<std::string> notes;   // e.g. "dropped 120 triangles, 4 hexahedra; kept 900 tetrahedra"
};

// Keeps VTK_TETRA (10) and the 4 corners of VTK_QUADRATIC_TETRA (24), counts the rest.
// Throws InputError(path, ...) for a tet with the wrong node count, a node index outside
// [0, num_points), or a file without tetrahedra.
TetSelection select_tets(const std::string& path, const CellList& cells, int64_t num_points);

// The rows of a #cells by #components array that belong to the kept cells.
Eigen::MatrixXd kept_rows(const Eigen::MatrixXd& values, const std::vector<int64_t>& kept_cells);

// A #rows by #components DataArray from values stored row by row.
DataArray make_data_array(const std::string& name, const std::vector<double>& values,
                          int64_t rows, int64_t components);

}  // namespace ballmap::detail
