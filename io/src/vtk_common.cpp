// SPDX-License-Identifier: GPL-3.0-or-later
#include "vtk_common.h"

#include <algorithm>
#include <bit>
#include <cstring>
#include <limits>
#include <map>

#include "ballmap/core/error.h"

namespace ballmap::detail {

namespace {

constexpr int kTetra = 10;
constexpr int kQuadraticTetra = 24;

template <class T>
T load(const char* p, bool big_endian) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, p, sizeof(T));
  if (big_endian != (std::endian::native == std::endian::big)) std::reverse(b, b + sizeof(T));
  T v;
  std::memcpy(&v, b, sizeof(T));
  return v;
}

template <class Out, class T>
void decode_as(std::string_view bytes, bool big_endian, std::vector<Out>& out) {
  const size_t n = bytes.size() / sizeof(T);
  out.resize(n);
  for (size_t i = 0; i < n; ++i) out[i] = static_cast<Out>(load<T>(bytes.data() + i * sizeof(T), big_endian));
}

template <class Out>
std::vector<Out> decode(std::string_view bytes, Scalar type, bool big_endian) {
  std::vector<Out> out;
  switch (type) {
    case Scalar::Int8: decode_as<Out, int8_t>(bytes, big_endian, out); break;
    case Scalar::UInt8: decode_as<Out, uint8_t>(bytes, big_endian, out); break;
    case Scalar::Int16: decode_as<Out, int16_t>(bytes, big_endian, out); break;
    case Scalar::UInt16: decode_as<Out, uint16_t>(bytes, big_endian, out); break;
    case Scalar::Int32: decode_as<Out, int32_t>(bytes, big_endian, out); break;
    case Scalar::UInt32: decode_as<Out, uint32_t>(bytes, big_endian, out); break;
    case Scalar::Int64: decode_as<Out, int64_t>(bytes, big_endian, out); break;
    case Scalar::UInt64: decode_as<Out, uint64_t>(bytes, big_endian, out); break;
    case Scalar::Float32: decode_as<Out, float>(bytes, big_endian, out); break;
    case Scalar::Float64: decode_as<Out, double>(bytes, big_endian, out); break;
  }
  return out;
}

struct CellName {
  const char* singular;
  const char* plural;
};

CellName cell_name(int64_t type) {
  static const std::map<int64_t, CellName> names = {
      {1, {"vertex", "vertices"}},
      {2, {"poly-vertex", "poly-vertices"}},
      {3, {"line", "lines"}},
      {4, {"polyline", "polylines"}},
      {5, {"triangle", "triangles"}},
      {6, {"triangle strip", "triangle strips"}},
      {7, {"polygon", "polygons"}},
      {8, {"pixel", "pixels"}},
      {9, {"quad", "quads"}},
      {10, {"tetrahedron", "tetrahedra"}},
      {11, {"voxel", "voxels"}},
      {12, {"hexahedron", "hexahedra"}},
      {13, {"wedge", "wedges"}},
      {14, {"pyramid", "pyramids"}},
      {15, {"pentagonal prism", "pentagonal prisms"}},
      {16, {"hexagonal prism", "hexagonal prisms"}},
      {21, {"quadratic edge", "quadratic edges"}},
      {22, {"quadratic triangle", "quadratic triangles"}},
      {23, {"quadratic quad", "quadratic quads"}},
      {24, {"quadratic tetrahedron", "quadratic tetrahedra"}},
      {25, {"quadratic hexahedron", "quadratic hexahedra"}},
      {26, {"quadratic wedge", "quadratic wedges"}},
      {27, {"quadratic pyramid", "quadratic pyramids"}},
      {42, {"polyhedron", "polyhedra"}},
  };
  auto it = names.find(type);
  return it == names.end() ? CellName{nullptr, nullptr} : it->second;
}

std::string count_of(int64_t count, int64_t type) {
  CellName name = cell_name(type);
  if (!name.singular) return std::to_string(count) + " cells of VTK type " + std::to_string(type);
  return std::to_string(count) + " " + (count == 1 ? name.singular : name.plural);
}

std::string list_counts(const std::map<int64_t, int64_t>& counts) {
  std::string s;
  for (const auto& [type, count] : counts) s += (s.empty() ? "" : ", ") + count_of(count, type);
  return s;
}

}  // namespace

size_t scalar_size(Scalar type) {
  switch (type) {
    case Scalar::Int8: case Scalar::UInt8: return 1;
    case Scalar::Int16: case Scalar::UInt16: return 2;
    case Scalar::Int32: case Scalar::UInt32: case Scalar::Float32: return 4;
    case Scalar::Int64: case Scalar::UInt64: case Scalar::Float64: return 8;
  }
  return 1;
}

bool scalar_is_float(Scalar type) { return type == Scalar::Float32 || type == Scalar::Float64; }

std::vector<double> decode_doubles(std::string_view bytes, Scalar type, bool big_endian) {
  return decode<double>(bytes, type, big_endian);
}

std::optional<std::vector<int64_t>> decode_integers(std::string_view bytes, Scalar type,
                                                    bool big_endian) {
  if (type == Scalar::UInt64) {
    std::vector<uint64_t> wide = decode<uint64_t>(bytes, type, big_endian);
    const uint64_t limit = static_cast<uint64_t>(std::numeric_limits<int64_t>::max());
    if (std::any_of(wide.begin(), wide.end(), [&](uint64_t v) { return v > limit; })) return std::nullopt;
    return std::vector<int64_t>(wide.begin(), wide.end());
  }
  return decode<int64_t>(bytes, type, big_endian);
}

TetSelection select_tets(const std::string& path, const CellList& cells, int64_t num_points) {
  TetSelection sel;
  std::map<int64_t, int64_t> dropped;
  int64_t quadratic = 0;
  const int64_t num_cells = static_cast<int64_t>(cells.types.size());
  for (int64_t c = 0; c < num_cells; ++c) {
    const int64_t type = cells.types[c];
    if (type != kTetra && type != kQuadraticTetra) {
      ++dropped[type];
      continue;
    }
    const int64_t nodes = cells.offsets[c + 1] - cells.offsets[c];
    const int64_t wanted = type == kTetra ? 4 : 10;
    if (nodes != wanted)
      throw InputError(path, "cell " + std::to_string(c) + " is a " + cell_name(type).singular + " with " +
                                 std::to_string(nodes) + " nodes, expected " + std::to_string(wanted));
    for (int k = 0; k < 4; ++k) {
      const int64_t v = cells.connectivity[cells.offsets[c] + k];
      if (v < 0 || v >= num_points)
        throw InputError(path, "cell " + std::to_string(c) + " uses point " + std::to_string(v) +
                                   ", outside 0.." + std::to_string(num_points - 1));
    }
    if (type == kQuadraticTetra) ++quadratic;
    sel.kept_cells.push_back(c);
  }
  if (sel.kept_cells.empty()) {
    if (num_cells == 0) throw InputError(path, "holds no cells, so no tetrahedra");
    throw InputError(path, "holds no tetrahedra (only " + list_counts(dropped) + ")");
  }
  const int64_t kept = static_cast<int64_t>(sel.kept_cells.size());
  if (kept > std::numeric_limits<int>::max()) throw InputError(path, "holds too many tetrahedra");
  sel.T.resize(kept, 4);
  for (int64_t t = 0; t < kept; ++t)
    for (int k = 0; k < 4; ++k)
      sel.T(t, k) = static_cast<int>(cells.connectivity[cells.offsets[sel.kept_cells[t]] + k]);

  std::string note;
  if (!dropped.empty()) note = "dropped " + list_counts(dropped) + "; kept " + count_of(kept, kTetra);
  if (quadratic > 0)
    note += (note.empty() ? "kept " + count_of(kept, kTetra) : std::string()) +
            " (only the 4 corner nodes of " + count_of(quadratic, kQuadraticTetra) + ")";
  if (!note.empty()) sel.notes.push_back(note);
  return sel;
}

Eigen::MatrixXd kept_rows(const Eigen::MatrixXd& values, const std::vector<int64_t>& kept_cells) {
  Eigen::MatrixXd out(static_cast<Eigen::Index>(kept_cells.size()), values.cols());
  for (size_t r = 0; r < kept_cells.size(); ++r) out.row(static_cast<Eigen::Index>(r)) = values.row(kept_cells[r]);
  return out;
}

DataArray make_data_array(const std::string& name, const std::vector<double>& values, int64_t rows,
                          int64_t components) {
  DataArray array{name, Eigen::MatrixXd(rows, components)};
  for (int64_t r = 0; r < rows; ++r)
    for (int64_t c = 0; c < components; ++c) array.values(r, c) = values[r * components + c];
  return array;
}

}  // namespace ballmap::detail
