// SPDX-License-Identifier: GPL-3.0-or-later
// VTK legacy .vtk UNSTRUCTURED_GRID reader, versions 1.0 to 5.1, ASCII and big-endian
// BINARY, with both CELLS layouts and the numeric POINT_DATA/CELL_DATA/FIELD arrays.
#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <limits>
#include <map>
#include <optional>
#include <sstream>

#include "ballmap/core/error.h"
#include "ballmap/io/text_reader.h"
#include "formats.h"
#include "vtk_common.h"

namespace ballmap::detail {

namespace {

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

std::vector<std::string> words(std::string_view line) {
  std::istringstream in{std::string(line)};
  std::vector<std::string> out;
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

// VTK writes special characters of array names as %XX.
std::string unescape_name(const std::string& name) {
  std::string out;
  for (size_t i = 0; i < name.size(); ++i) {
    if (name[i] == '%' && i + 2 < name.size() && std::isxdigit(static_cast<unsigned char>(name[i + 1])) &&
        std::isxdigit(static_cast<unsigned char>(name[i + 2]))) {
      out += static_cast<char>(std::strtol(name.substr(i + 1, 2).c_str(), nullptr, 16));
      i += 2;
    } else {
      out += name[i];
    }
  }
  return out;
}

std::optional<Scalar> legacy_scalar(const std::string& name) {
  static const std::map<std::string, Scalar> types = {
      {"char", Scalar::Int8},          {"unsigned_char", Scalar::UInt8},   {"short", Scalar::Int16},
      {"unsigned_short", Scalar::UInt16}, {"int", Scalar::Int32},          {"unsigned_int", Scalar::UInt32},
      {"long", Scalar::Int64},         {"unsigned_long", Scalar::UInt64},  {"float", Scalar::Float32},
      {"double", Scalar::Float64},     {"vtkidtype", Scalar::Int32},       {"vtktypeint8", Scalar::Int8},
      {"vtktypeuint8", Scalar::UInt8}, {"vtktypeint16", Scalar::Int16},    {"vtktypeuint16", Scalar::UInt16},
      {"vtktypeint32", Scalar::Int32}, {"vtktypeuint32", Scalar::UInt32},  {"vtktypeint64", Scalar::Int64},
      {"vtktypeuint64", Scalar::UInt64}, {"vtktypefloat32", Scalar::Float32}, {"vtktypefloat64", Scalar::Float64}};
  auto it = types.find(lower(name));
  if (it == types.end()) return std::nullopt;
  return it->second;
}

enum class Section { None, Point, Cell };

class LegacyReader {
 public:
  explicit LegacyReader(const std::string& path) : in_(path) {}
  MeshFile read();

 private:
  void header();
  std::vector<std::string> header_words(size_t wanted, const char* keyword);
  int64_t count(const std::string& text, const char* what);
  Scalar scalar_type(const std::string& name, const std::string& array);
  std::string binary_bytes(int64_t count, Scalar type, const std::string& what);
  std::vector<double> reals(int64_t count, Scalar type, const std::string& what);
  std::vector<int64_t> integers(int64_t count, Scalar type, const std::string& what);
  [[noreturn]] void fail_at(int line, const std::string& fault) const;
  void ensure_room(int64_t count, const std::string& what);
  bool next_keyword_is(const char* keyword);
  void skip_metadata();
  void skip_metadata_block();
  void points(const std::vector<std::string>& args);
  void cells(const std::vector<std::string>& args);
  void cells_with_counts(int64_t num_cells, int64_t size);
  void cells_with_offsets(int64_t num_offsets, int64_t size);
  void cell_types(const std::vector<std::string>& args);
  void attribute(const std::string& keyword);
  void field(const std::vector<std::string>& args);
  void add_array(const std::string& name, int64_t components, Scalar type);
  int64_t section_rows(const std::string& keyword);
  MeshFile assemble();

  TextReader in_;
  bool binary_ = false;
  std::optional<RowMatrixX3d> points_;
  std::optional<CellList> cells_;
  std::optional<std::vector<int64_t>> types_;
  Section section_ = Section::None;
  int64_t point_rows_ = -1, cell_rows_ = -1;  // the counts given by POINT_DATA and CELL_DATA
  std::vector<DataArray> point_data_, cell_data_;
};

void LegacyReader::header() {
  const std::string first = std::string(in_.rest_of_line());
  const std::string magic = "# vtk datafile version";
  if (lower(first).rfind(magic, 0) != 0) in_.fail("not a VTK legacy file (no '# vtk DataFile Version' line)");
  const std::string version = first.substr(magic.size());
  const double v = std::strtod(version.c_str(), nullptr);
  if (v < 1.0 || v > 5.1 + 1e-9) in_.fail("VTK legacy version" + version + " is not supported (1.0 to 5.1 are)");
  in_.rest_of_line();  // title
  const std::string mode = lower(in_.token("ASCII or BINARY"));
  if (mode != "ascii" && mode != "binary") in_.fail("expected ASCII or BINARY, found '" + mode + "'");
  binary_ = mode == "binary";
  if (lower(in_.token("DATASET")) != "dataset") in_.fail("expected the DATASET line");
  const std::string dataset(in_.token("the dataset type"));
  if (lower(dataset) != "unstructured_grid") in_.fail("holds " + dataset + ", not an UNSTRUCTURED_GRID tet mesh");
  in_.rest_of_line();
}

// The rest of a keyword's line, which must have at least `wanted` words; binary data follows it.
std::vector<std::string> LegacyReader::header_words(size_t wanted, const char* keyword) {
  const int line = in_.line();
  std::vector<std::string> w = words(in_.rest_of_line());
  if (w.size() < wanted)
    fail_at(line, std::string(keyword) + " line has " + std::to_string(w.size()) + " fields after the keyword, expected " +
                      std::to_string(wanted));
  return w;
}

void LegacyReader::fail_at(int line, const std::string& fault) const {
  throw InputError(in_.path(), "line " + std::to_string(line) + ": " + fault);
}

// Checks that count ASCII values (each a character and a separator) can still be in the
// file before anything is allocated for them.
void LegacyReader::ensure_room(int64_t count, const std::string& what) {
  const size_t available = in_.contents().size() - std::min(in_.offset(), in_.contents().size());
  if (static_cast<uint64_t>(count) > (available + 1) / 2)
    in_.fail(what + ": " + std::to_string(count) + " values announced, but only " + std::to_string(available) +
             " bytes are left in the file (truncated?)");
}

int64_t LegacyReader::count(const std::string& text, const char* what) {
  char* end = nullptr;
  const long long n = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || n < 0) in_.fail(std::string("expected ") + what + ", found '" + text + "'");
  if (static_cast<unsigned long long>(n) > in_.contents().size())
    in_.fail(std::string(what) + " " + text + " is larger than the file could hold");
  return n;
}

Scalar LegacyReader::scalar_type(const std::string& name, const std::string& array) {
  std::optional<Scalar> type = legacy_scalar(name);
  if (!type) in_.fail(array + " has type " + name + "; ballmap reads numeric arrays only");
  return *type;
}

std::string LegacyReader::binary_bytes(int64_t count, Scalar type, const std::string& what) {
  const size_t size = scalar_size(type);
  const size_t start = std::min(in_.offset(), in_.contents().size());
  const size_t available = in_.contents().size() - start;
  if (static_cast<uint64_t>(count) > available / size)
    in_.fail(what + ": " + std::to_string(count) + " binary values need " + std::to_string(count * size) +
             " bytes, only " + std::to_string(available) + " are left in the file (truncated?)");
  const std::string bytes = in_.contents().substr(start, static_cast<size_t>(count) * size);
  in_.seek(start + bytes.size(), in_.line() + static_cast<int>(std::count(bytes.begin(), bytes.end(), '\n')));
  return bytes;
}

std::vector<double> LegacyReader::reals(int64_t count, Scalar type, const std::string& what) {
  if (binary_) return decode_doubles(binary_bytes(count, type, what), type, true);
  ensure_room(count, what);
  std::vector<double> values(static_cast<size_t>(count));
  for (double& v : values) v = in_.real(what.c_str());
  return values;
}

std::vector<int64_t> LegacyReader::integers(int64_t count, Scalar type, const std::string& what) {
  if (scalar_is_float(type)) in_.fail(what + " must have an integer type");
  if (binary_) {
    std::optional<std::vector<int64_t>> values = decode_integers(binary_bytes(count, type, what), type, true);
    if (!values) in_.fail(what + " holds a value too large for a 64-bit signed integer");
    return *std::move(values);
  }
  ensure_room(count, what);
  std::vector<int64_t> values(static_cast<size_t>(count));
  for (int64_t& v : values) v = in_.integer(what.c_str());
  return values;
}

// Consumes the next token if it is `keyword` (any case); otherwise leaves the position.
bool LegacyReader::next_keyword_is(const char* keyword) {
  const size_t offset = in_.offset();
  const int line = in_.line();
  if (!in_.at_end() && lower(in_.token(keyword)) == keyword) return true;
  in_.seek(offset, line);
  return false;
}

// VTK 5 may follow an array with "METADATA" and lines up to a blank one.
void LegacyReader::skip_metadata() {
  if (next_keyword_is("metadata")) skip_metadata_block();
}

void LegacyReader::skip_metadata_block() {
  in_.rest_of_line();
  while (in_.offset() < in_.contents().size() && !words(in_.rest_of_line()).empty()) {
  }
}

void LegacyReader::points(const std::vector<std::string>& args) {
  const int64_t n = count(args[0], "the number of points");
  if (n > std::numeric_limits<int>::max()) in_.fail("too many points for ballmap");
  const std::vector<double> xyz = reals(3 * n, scalar_type(args[1], "POINTS"), "a point coordinate");
  skip_metadata();
  RowMatrixX3d V(n, 3);
  for (int64_t i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) V(i, k) = xyz[3 * i + k];
  points_ = std::move(V);
}

void LegacyReader::cells(const std::vector<std::string>& args) {
  const int64_t first = count(args[0], "the number of cells");
  const int64_t size = count(args[1], "the cell list size");
  if (next_keyword_is("offsets"))
    cells_with_offsets(first, size);
  else
    cells_with_counts(first, size);
}

// Layout before 5.0: each cell is its node count followed by its nodes, all Int32.
void LegacyReader::cells_with_counts(int64_t num_cells, int64_t size) {
  const std::vector<int64_t> list = integers(size, Scalar::Int32, "a CELLS entry");
  skip_metadata();
  CellList cells;
  cells.offsets.push_back(0);
  size_t pos = 0;
  for (int64_t c = 0; c < num_cells; ++c) {
    const int64_t nodes = pos < list.size() ? list[pos] : -1;
    if (nodes < 0 || static_cast<uint64_t>(nodes) > list.size() - pos - 1)
      in_.fail("CELLS: cell " + std::to_string(c) + " runs past the " + std::to_string(size) +
               " entries the CELLS line announced");
    cells.connectivity.insert(cells.connectivity.end(), list.begin() + pos + 1, list.begin() + pos + 1 + nodes);
    cells.offsets.push_back(cells.offsets.back() + nodes);
    pos += 1 + nodes;
  }
  if (pos != list.size())
    in_.fail("CELLS: the " + std::to_string(num_cells) + " cells use " + std::to_string(pos) + " entries, the CELLS line announced " +
             std::to_string(size));
  cells_ = std::move(cells);
}

// Layout of 5.x: "OFFSETS type" with #cells+1 values, then "CONNECTIVITY type".
void LegacyReader::cells_with_offsets(int64_t num_offsets, int64_t size) {
  CellList cells;
  std::vector<std::string> args = header_words(1, "OFFSETS");
  cells.offsets = integers(num_offsets, scalar_type(args[0], "OFFSETS"), "a cell offset");
  skip_metadata();
  if (!next_keyword_is("connectivity")) in_.fail("expected CONNECTIVITY after the OFFSETS array");
  args = header_words(1, "CONNECTIVITY");
  cells.connectivity = integers(size, scalar_type(args[0], "CONNECTIVITY"), "a cell node");
  skip_metadata();
  if (cells.offsets.empty()) cells.offsets.push_back(0);
  if (cells.offsets.front() != 0) in_.fail("OFFSETS must start at 0, not " + std::to_string(cells.offsets.front()));
  for (size_t c = 1; c < cells.offsets.size(); ++c)
    if (cells.offsets[c] < cells.offsets[c - 1])
      in_.fail("OFFSETS are out of order at cell " + std::to_string(c - 1) + " (" + std::to_string(cells.offsets[c]) +
               " after " + std::to_string(cells.offsets[c - 1]) + ")");
  if (cells.offsets.back() != size)
    in_.fail("OFFSETS end at " + std::to_string(cells.offsets.back()) + " but CONNECTIVITY holds " +
             std::to_string(size) + " values");
  cells_ = std::move(cells);
}

void LegacyReader::cell_types(const std::vector<std::string>& args) {
  const int64_t n = count(args[0], "the number of cell types");
  types_ = integers(n, Scalar::Int32, "a cell type");
  skip_metadata();
}

int64_t LegacyReader::section_rows(const std::string& keyword) {
  if (section_ == Section::None) in_.fail(keyword + " outside POINT_DATA and CELL_DATA");
  return section_ == Section::Point ? point_rows_ : cell_rows_;
}

void LegacyReader::add_array(const std::string& name, int64_t components, Scalar type) {
  const int64_t rows = section_rows(name);
  if (components < 1 || components > 1'000'000) in_.fail("array " + name + " has " + std::to_string(components) + " components");
  const std::vector<double> values = reals(rows * components, type, "a value of array " + name);
  skip_metadata();
  (section_ == Section::Point ? point_data_ : cell_data_).push_back(make_data_array(name, values, rows, components));
}

// SCALARS, VECTORS, NORMALS, TENSORS, ... inside POINT_DATA or CELL_DATA.
void LegacyReader::attribute(const std::string& keyword) {
  if (keyword == "scalars") {
    const std::vector<std::string> a = header_words(2, "SCALARS");
    const int64_t components = a.size() > 2 ? count(a[2], "the number of components") : 1;
    if (next_keyword_is("lookup_table")) in_.rest_of_line();
    add_array(unescape_name(a[0]), components, scalar_type(a[1], "SCALARS " + a[0]));
  } else if (keyword == "vectors" || keyword == "normals" || keyword == "tensors" || keyword == "tensors6") {
    const std::vector<std::string> a = header_words(2, keyword.c_str());
    const int64_t components = keyword == "tensors" ? 9 : keyword == "tensors6" ? 6 : 3;
    add_array(unescape_name(a[0]), components, scalar_type(a[1], a[0]));
  } else if (keyword == "texture_coordinates") {
    const std::vector<std::string> a = header_words(3, "TEXTURE_COORDINATES");
    add_array(unescape_name(a[0]), count(a[1], "the texture dimension"), scalar_type(a[2], a[0]));
  } else if (keyword == "global_ids" || keyword == "pedigree_ids") {
    const std::vector<std::string> a = header_words(2, keyword.c_str());
    add_array(unescape_name(a[0]), 1, scalar_type(a[1], a[0]));
  } else if (keyword == "color_scalars") {
    const std::vector<std::string> a = header_words(2, "COLOR_SCALARS");
    add_array(unescape_name(a[0]), count(a[1], "the number of color components"),
              binary_ ? Scalar::UInt8 : Scalar::Float32);
  } else {  // a LOOKUP_TABLE of RGBA entries: not mesh data
    const std::vector<std::string> a = header_words(2, "LOOKUP_TABLE");
    reals(4 * count(a[1], "the lookup table size"), binary_ ? Scalar::UInt8 : Scalar::Float32, "a LOOKUP_TABLE entry");
    skip_metadata();
  }
}

// FIELD name #arrays, then per array "name #components #tuples type" and its values.
void LegacyReader::field(const std::vector<std::string>& args) {
  const int64_t num_arrays = count(args[1], "the number of FIELD arrays");
  const Section owner = section_;
  for (int64_t i = 0; i < num_arrays; ++i) {
    const std::string name = unescape_name(std::string(in_.token("a FIELD array name")));
    if (name == "NULL_ARRAY") continue;
    const std::vector<std::string> a = header_words(3, "FIELD array");
    const int64_t components = count(a[0], "the number of components");
    const int64_t tuples = count(a[1], "the number of tuples");
    const Scalar type = scalar_type(a[2], "FIELD array " + name);
    if (owner == Section::None) {  // dataset field data: not per point or cell
      reals(components * tuples, type, "a value of FIELD array " + name);
      skip_metadata();
      continue;
    }
    if (tuples != section_rows(name))
      in_.fail("FIELD array " + name + " has " + std::to_string(tuples) + " tuples, expected " +
               std::to_string(section_rows(name)));
    add_array(name, components, type);
  }
}

MeshFile LegacyReader::read() {
  header();
  static const char* const kAttributes[] = {"scalars", "color_scalars", "lookup_table", "vectors", "normals",
                                            "texture_coordinates", "tensors", "tensors6", "global_ids",
                                            "pedigree_ids"};
  while (!in_.at_end()) {
    const std::string keyword = lower(in_.token("a section keyword"));
    if (keyword == "points") {
      points(header_words(2, "POINTS"));
    } else if (keyword == "cells") {
      cells(header_words(2, "CELLS"));
    } else if (keyword == "cell_types") {
      cell_types(header_words(1, "CELL_TYPES"));
    } else if (keyword == "point_data" || keyword == "cell_data") {
      const bool point = keyword == "point_data";
      (point ? point_rows_ : cell_rows_) = count(header_words(1, keyword.c_str())[0], "the number of data rows");
      section_ = point ? Section::Point : Section::Cell;
    } else if (keyword == "field") {
      field(header_words(2, "FIELD"));
    } else if (keyword == "metadata") {
      skip_metadata_block();
    } else if (std::find(std::begin(kAttributes), std::end(kAttributes), keyword) != std::end(kAttributes)) {
      attribute(keyword);
    } else {
      in_.fail("unexpected '" + keyword + "' (expected POINTS, CELLS, CELL_TYPES, POINT_DATA or CELL_DATA)");
    }
  }
  return assemble();
}

MeshFile LegacyReader::assemble() {
  const std::string& path = in_.path();
  if (!points_) throw InputError(path, "has no POINTS section");
  if (!cells_) throw InputError(path, "has no CELLS section");
  if (!types_) throw InputError(path, "has no CELL_TYPES section");
  const int64_t num_points = points_->rows();
  const int64_t num_cells = static_cast<int64_t>(cells_->offsets.size()) - 1;
  if (static_cast<int64_t>(types_->size()) != num_cells)
    throw InputError(path, "CELL_TYPES lists " + std::to_string(types_->size()) + " cells, CELLS " +
                               std::to_string(num_cells));
  if (!point_data_.empty() && point_rows_ != num_points)
    throw InputError(path, "POINT_DATA has " + std::to_string(point_rows_) + " rows for " +
                               std::to_string(num_points) + " points");
  if (!cell_data_.empty() && cell_rows_ != num_cells)
    throw InputError(path, "CELL_DATA has " + std::to_string(cell_rows_) + " rows for " +
                               std::to_string(num_cells) + " cells");
  cells_->types = std::move(*types_);
  TetSelection sel = select_tets(path, *cells_, num_points);
  MeshFile out;
  out.mesh.V = std::move(*points_);
  out.mesh.T = std::move(sel.T);
  out.point_data = std::move(point_data_);
  for (DataArray& a : cell_data_) out.cell_data.push_back({a.name, kept_rows(a.values, sel.kept_cells)});
  out.notes = std::move(sel.notes);
  return out;
}

}  // namespace

MeshFile read_vtk_legacy(const std::string& path) { return LegacyReader(path).read(); }

}  // namespace ballmap::detail
