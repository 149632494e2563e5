// SPDX-License-Identifier: GPL-3.0-or-later
// VTK XML UnstructuredGrid (.vtu): reader for ascii, inline base64, appended raw or base64
// data, optionally zlib-compressed; writer for zlib-compressed base64 with UInt64 headers.
#include <zlib.h>

#include <algorithm>
#include <bit>
#include <cctype>
#include <charconv>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>
#include <type_traits>

#include "ballmap/core/error.h"
#include "ballmap/io/atomic_write.h"
#include "ballmap/io/text_reader.h"
#include "base64.h"
#include "formats.h"
#include "vtk_common.h"
#include "xml_scan.h"

namespace ballmap::detail {

namespace {

// zlib cannot expand data by more than about 1032:1; a larger claim is corrupt.
constexpr uint64_t kMaxZlibRatio = 1032;
constexpr size_t kWriteBlockSize = 32768;

std::optional<Scalar> scalar_named(std::string_view name) {
  static const std::map<std::string_view, Scalar> types = {
      {"Int8", Scalar::Int8},       {"UInt8", Scalar::UInt8},     {"Int16", Scalar::Int16},
      {"UInt16", Scalar::UInt16},   {"Int32", Scalar::Int32},     {"UInt32", Scalar::UInt32},
      {"Int64", Scalar::Int64},     {"UInt64", Scalar::UInt64},   {"Float32", Scalar::Float32},
      {"Float64", Scalar::Float64}};
  auto it = types.find(name);
  if (it == types.end()) return std::nullopt;
  return it->second;
}

// Where the bytes of one binary DataArray come from: base64 text or raw appended bytes.
class ByteSource {
 public:
  virtual ~ByteSource() = default;
  virtual std::string read(size_t n) = 0;  // throws Base64Error when the data ends first
  virtual size_t max_remaining() const = 0;
};

class Base64Source : public ByteSource {
 public:
  explicit Base64Source(std::string_view text) : decoder_(text) {}
  std::string read(size_t n) override { return decoder_.read(n); }
  size_t max_remaining() const override { return decoder_.max_remaining(); }

 private:
  Base64Decoder decoder_;
};

class RawSource : public ByteSource {
 public:
  explicit RawSource(std::string_view bytes) : bytes_(bytes) {}
  std::string read(size_t n) override {
    if (n > bytes_.size() - pos_) throw Base64Error("truncated appended data");
    std::string out(bytes_.substr(pos_, n));
    pos_ += n;
    return out;
  }
  size_t max_remaining() const override { return bytes_.size() - pos_; }

 private:
  std::string_view bytes_;
  size_t pos_ = 0;
};

struct Encoding {
  bool big_endian = false;
  size_t header_size = 4;  // UInt32 or UInt64 header words
  bool zlib = false;
};

class VtuReader {
 public:
  explicit VtuReader(const std::string& path) : path_(path), file_(path) {}
  MeshFile read();

 private:
  [[noreturn]] void fail(const std::string& fault) const { throw InputError(path_, fault); }
  [[noreturn]] void fail(const XmlElement& e, const std::string& fault) const;
  void read_encoding(const XmlElement& root);
  const XmlElement& single_piece(const XmlElement& root) const;
  int64_t count_attribute(const XmlElement& piece, const char* key) const;
  Scalar array_type(const XmlElement& array) const;
  int64_t components(const XmlElement& array) const;
  std::string binary_payload(const XmlElement& array);
  // The bytes of a binary or appended array of `type`, checked to hold whole values;
  // nullopt for an ascii one.
  std::optional<std::string> binary_values(const XmlElement& array, Scalar type);
  std::string payload(const XmlElement& array, ByteSource& source);
  uint64_t header_word(ByteSource& source);
  std::string inflate_blocks(const XmlElement& array, ByteSource& source);
  std::vector<double> doubles(const XmlElement& array);
  std::vector<int64_t> integers(const XmlElement& array);
  template <class T>
  std::vector<T> ascii_values(const XmlElement& array);
  const XmlElement& named_array(const XmlElement& parent, const char* name) const;
  RowMatrixX3d points(const XmlElement& piece, int64_t num_points);
  CellList cells(const XmlElement& piece, int64_t num_cells);
  std::vector<DataArray> data_arrays(const XmlElement* section, int64_t rows, const char* what);

  std::string path_;
  TextReader file_;
  XmlDocument doc_;
  Encoding enc_;
  std::vector<std::string> notes_;
};

void VtuReader::fail(const XmlElement& e, const std::string& fault) const {
  const std::string* name = e.attribute("Name");
  const std::string what = "<" + e.name + (name ? " Name=\"" + *name + "\"" : std::string()) + ">";
  throw InputError(path_, "line " + std::to_string(e.line) + ": " + what + " " + fault);
}

void VtuReader::read_encoding(const XmlElement& root) {
  const std::string* order = root.attribute("byte_order");
  if (order && *order != "LittleEndian" && *order != "BigEndian")
    fail(root, "has byte_order \"" + *order + "\" (expected LittleEndian or BigEndian)");
  enc_.big_endian = order && *order == "BigEndian";
  const std::string* header = root.attribute("header_type");
  if (header && *header != "UInt32" && *header != "UInt64")
    fail(root, "has header_type \"" + *header + "\" (expected UInt32 or UInt64)");
  enc_.header_size = header && *header == "UInt64" ? 8 : 4;
  const std::string* compressor = root.attribute("compressor");
  if (compressor && !compressor->empty() && *compressor != "vtkZLibDataCompressor")
    fail(root, "uses compressor " + *compressor + "; ballmap reads uncompressed or vtkZLibDataCompressor data");
  enc_.zlib = compressor && !compressor->empty();
}

const XmlElement& VtuReader::single_piece(const XmlElement& root) const {
  const XmlElement* grid = root.child("UnstructuredGrid");
  if (!grid) fail(root, "has no <UnstructuredGrid> element");
  const auto pieces = std::count_if(grid->children.begin(), grid->children.end(),
                                    [](const XmlElement& c) { return c.name == "Piece"; });
  if (pieces == 0) fail(*grid, "has no <Piece>");
  if (pieces > 1) fail(*grid, "has " + std::to_string(pieces) + " pieces; ballmap reads single-piece files");
  return *grid->child("Piece");
}

int64_t VtuReader::count_attribute(const XmlElement& piece, const char* key) const {
  const std::string* value = piece.attribute(key);
  if (!value) fail(piece, std::string("has no ") + key + " attribute");
  int64_t n = -1;
  auto [p, ec] = std::from_chars(value->data(), value->data() + value->size(), n);
  if (ec != std::errc() || p != value->data() + value->size() || n < 0)
    fail(piece, std::string("has ") + key + "=\"" + *value + "\" (expected a count)");
  return n;
}

Scalar VtuReader::array_type(const XmlElement& array) const {
  const std::string* type = array.attribute("type");
  if (!type) fail(array, "has no type attribute");
  std::optional<Scalar> scalar = scalar_named(*type);
  if (!scalar) fail(array, "has type \"" + *type + "\", not a numeric type (Int8 ... UInt64, Float32, Float64)");
  return *scalar;
}

int64_t VtuReader::components(const XmlElement& array) const {
  const std::string* value = array.attribute("NumberOfComponents");
  if (!value) return 1;
  int64_t n = 0;
  auto [p, ec] = std::from_chars(value->data(), value->data() + value->size(), n);
  if (ec != std::errc() || p != value->data() + value->size() || n < 1 || n > 1'000'000)
    fail(array, "has NumberOfComponents=\"" + *value + "\"");
  return n;
}

uint64_t VtuReader::header_word(ByteSource& source) {
  const std::string bytes = source.read(enc_.header_size);
  uint64_t word = 0;
  for (size_t i = 0; i < bytes.size(); ++i) {
    const uint64_t byte = static_cast<unsigned char>(bytes[enc_.big_endian ? i : bytes.size() - 1 - i]);
    word = word << 8 | byte;
  }
  return word;
}

// Blocked zlib: header [#blocks, block size, last block size, compressed sizes...].
std::string VtuReader::inflate_blocks(const XmlElement& array, ByteSource& source) {
  const uint64_t num_blocks = header_word(source);
  const uint64_t block_size = header_word(source);
  const uint64_t last_size = header_word(source);
  if (num_blocks > source.max_remaining() / enc_.header_size)
    fail(array, "has a zlib header for " + std::to_string(num_blocks) + " blocks, more than the data holds");
  std::vector<uint64_t> compressed(num_blocks);
  for (uint64_t& c : compressed) c = header_word(source);
  std::string out;
  for (uint64_t b = 0; b < num_blocks; ++b) {
    const uint64_t size = b + 1 == num_blocks && last_size != 0 ? last_size : block_size;
    if (compressed[b] > source.max_remaining())
      fail(array, "zlib block " + std::to_string(b) + " is truncated");
    if (size > compressed[b] * kMaxZlibRatio + 64)
      fail(array, "zlib block " + std::to_string(b) + " claims " + std::to_string(size) + " bytes from " +
                      std::to_string(compressed[b]) + " compressed bytes");
    const std::string packed = source.read(compressed[b]);
    const size_t start = out.size();
    out.resize(start + size);
    uLongf length = static_cast<uLongf>(size);
    const int status = uncompress(reinterpret_cast<Bytef*>(out.data() + start), &length,
                                  reinterpret_cast<const Bytef*>(packed.data()), static_cast<uLong>(packed.size()));
    if (status != Z_OK || length != size)
      fail(array, "zlib block " + std::to_string(b) + " is corrupt or truncated (does not inflate to " +
                      std::to_string(size) + " bytes)");
  }
  return out;
}

std::string VtuReader::payload(const XmlElement& array, ByteSource& source) {
  if (enc_.zlib) return inflate_blocks(array, source);
  const uint64_t size = header_word(source);
  if (size > source.max_remaining())
    fail(array, "declares " + std::to_string(size) + " bytes of data but the file holds fewer (truncated?)");
  return source.read(size);
}

std::string VtuReader::binary_payload(const XmlElement& array) {
  const std::string* format = array.attribute("format");
  try {
    if (*format == "binary") {
      Base64Source source(array.text);
      return payload(array, source);
    }
    const std::string* offset_text = array.attribute("offset");
    if (!offset_text) fail(array, "has format=\"appended\" but no offset");
    if (!doc_.has_appended) fail(array, "has format=\"appended\" but the file has no <AppendedData>");
    uint64_t offset = 0;
    auto [p, ec] = std::from_chars(offset_text->data(), offset_text->data() + offset_text->size(), offset);
    if (ec != std::errc() || p != offset_text->data() + offset_text->size() || offset > doc_.appended.size())
      fail(array, "has offset=\"" + *offset_text + "\", outside the appended data");
    const std::string_view data = doc_.appended.substr(offset);
    if (doc_.appended_encoding == "base64") {
      Base64Source source(data);
      return payload(array, source);
    }
    if (doc_.appended_encoding != "raw")
      fail("<AppendedData> has encoding \"" + doc_.appended_encoding + "\" (expected raw or base64)");
    RawSource source(data);
    return payload(array, source);
  } catch (const Base64Error& e) {
    fail(array, std::string("has bad binary data: ") + e.what());
  }
}

template <class T>
std::vector<T> VtuReader::ascii_values(const XmlElement& array) {
  std::vector<T> values;
  const char* p = array.text.data();
  const char* end = p + array.text.size();
  auto space = [](char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; };
  while (true) {
    while (p < end && space(*p)) ++p;
    if (p == end) break;
    const char* token_end = std::find_if(p, end, space);
    T v{};
    auto [q, ec] = std::from_chars(p, token_end, v);
    if (ec == std::errc::result_out_of_range && std::is_floating_point_v<T>)
      v = static_cast<T>(std::strtod(std::string(p, token_end).c_str(), nullptr));
    else if (ec != std::errc() || q != token_end)
      fail(array, "has '" + std::string(p, std::min<ptrdiff_t>(token_end - p, 30)) + "' as value " +
                      std::to_string(values.size()) + ", not a number");
    values.push_back(v);
    p = token_end;
  }
  return values;
}

std::optional<std::string> VtuReader::binary_values(const XmlElement& array, Scalar type) {
  const std::string* format = array.attribute("format");
  if (!format || *format == "ascii") return std::nullopt;
  if (*format != "binary" && *format != "appended")
    fail(array, "has format=\"" + *format + "\" (expected ascii, binary or appended)");
  std::string bytes = binary_payload(array);
  if (bytes.size() % scalar_size(type) != 0)
    fail(array, "holds " + std::to_string(bytes.size()) + " bytes, not a whole number of values");
  return bytes;
}

std::vector<double> VtuReader::doubles(const XmlElement& array) {
  const Scalar type = array_type(array);
  const std::optional<std::string> bytes = binary_values(array, type);
  if (!bytes) return ascii_values<double>(array);
  return decode_doubles(*bytes, type, enc_.big_endian);
}

std::vector<int64_t> VtuReader::integers(const XmlElement& array) {
  const Scalar type = array_type(array);
  if (scalar_is_float(type)) fail(array, "has a floating-point type; an integer type is needed");
  const std::optional<std::string> bytes = binary_values(array, type);
  if (!bytes) return ascii_values<int64_t>(array);
  std::optional<std::vector<int64_t>> values = decode_integers(*bytes, type, enc_.big_endian);
  if (!values) fail(array, "holds a value too large for a 64-bit signed integer");
  return *std::move(values);
}

const XmlElement& VtuReader::named_array(const XmlElement& parent, const char* name) const {
  for (const XmlElement& c : parent.children) {
    const std::string* n = c.attribute("Name");
    if (c.name == "DataArray" && n && *n == name) return c;
  }
  fail(parent, std::string("has no '") + name + "' DataArray");
}

RowMatrixX3d VtuReader::points(const XmlElement& piece, int64_t num_points) {
  const XmlElement* section = piece.child("Points");
  if (!section) fail(piece, "has no <Points>");
  const XmlElement* array = section->child("DataArray");
  if (!array) fail(*section, "has no DataArray");
  if (components(*array) != 3) fail(*array, "has NumberOfComponents other than 3");
  const std::vector<double> xyz = doubles(*array);
  if (static_cast<int64_t>(xyz.size()) != 3 * num_points)
    fail(*array, "holds " + std::to_string(xyz.size()) + " values, expected " + std::to_string(3 * num_points) +
                     " (3 per point, NumberOfPoints=" + std::to_string(num_points) + ")");
  RowMatrixX3d V(num_points, 3);
  for (int64_t i = 0; i < num_points; ++i)
    for (int k = 0; k < 3; ++k) V(i, k) = xyz[3 * i + k];
  return V;
}

CellList VtuReader::cells(const XmlElement& piece, int64_t num_cells) {
  const XmlElement* section = piece.child("Cells");
  if (!section) fail(piece, "has no <Cells>");
  const XmlElement& offsets_array = named_array(*section, "offsets");
  const XmlElement& types_array = named_array(*section, "types");
  CellList cells;
  cells.connectivity = integers(named_array(*section, "connectivity"));
  const std::vector<int64_t> ends = integers(offsets_array);
  cells.types = integers(types_array);
  const auto expect_cells = [&](const XmlElement& array, size_t size) {
    if (static_cast<int64_t>(size) != num_cells)
      fail(array, "holds " + std::to_string(size) + " values, expected NumberOfCells=" + std::to_string(num_cells));
  };
  expect_cells(offsets_array, ends.size());
  expect_cells(types_array, cells.types.size());
  cells.offsets.reserve(ends.size() + 1);
  cells.offsets.push_back(0);
  for (size_t c = 0; c < ends.size(); ++c) {
    if (ends[c] < cells.offsets.back())
      fail(offsets_array, "is out of order at cell " + std::to_string(c) + " (" + std::to_string(ends[c]) +
                              " after " + std::to_string(cells.offsets.back()) + ")");
    cells.offsets.push_back(ends[c]);
  }
  if (cells.offsets.back() != static_cast<int64_t>(cells.connectivity.size()))
    fail(offsets_array, "ends at " + std::to_string(cells.offsets.back()) + " but connectivity holds " +
                            std::to_string(cells.connectivity.size()) + " values");
  return cells;
}

std::vector<DataArray> VtuReader::data_arrays(const XmlElement* section, int64_t rows, const char* what) {
  std::vector<DataArray> arrays;
  if (!section) return arrays;
  for (const XmlElement& array : section->children) {
    if (array.name != "DataArray") continue;
    const std::string* name = array.attribute("Name");
    const std::string* type = array.attribute("type");
    if (type && !scalar_named(*type)) {
      notes_.push_back(std::string("skipped ") + what + " array '" + (name ? *name : "") + "' of type " + *type);
      continue;
    }
    const int64_t comps = components(array);
    const std::vector<double> values = doubles(array);
    if (static_cast<int64_t>(values.size()) != rows * comps)
      fail(array, "holds " + std::to_string(values.size()) + " values, expected " + std::to_string(rows * comps) +
                      " (" + std::to_string(comps) + " per " + what + ", " + std::to_string(rows) + " " + what + "s)");
    arrays.push_back(make_data_array(name ? *name : std::string(), values, rows, comps));
  }
  return arrays;
}

MeshFile VtuReader::read() {
  doc_ = parse_xml(path_, file_.contents());
  const XmlElement& root = doc_.root;
  if (root.name != "VTKFile") fail(root, "is the root element, not <VTKFile>: not a VTK XML file");
  const std::string* type = root.attribute("type");
  if (!type) fail(root, "has no type attribute");
  if (*type != "UnstructuredGrid") fail("holds " + *type + ", not an UnstructuredGrid tet mesh");
  read_encoding(root);
  const XmlElement& piece = single_piece(root);
  const int64_t num_points = count_attribute(piece, "NumberOfPoints");
  const int64_t num_cells = count_attribute(piece, "NumberOfCells");
  if (num_points > std::numeric_limits<int>::max()) fail(piece, "has too many points for ballmap");

  MeshFile out;
  out.mesh.V = points(piece, num_points);
  const CellList cell_list = cells(piece, num_cells);
  TetSelection sel = select_tets(path_, cell_list, num_points);
  out.mesh.T = std::move(sel.T);
  out.point_data = data_arrays(piece.child("PointData"), num_points, "point");
  for (DataArray& a : data_arrays(piece.child("CellData"), num_cells, "cell"))
    out.cell_data.push_back({a.name, kept_rows(a.values, sel.kept_cells)});
  out.notes = std::move(sel.notes);
  out.notes.insert(out.notes.end(), notes_.begin(), notes_.end());
  return out;
}

// --- writer ---

template <class T>
void append_little_endian(std::string& out, T value) {
  char b[sizeof(T)];
  std::memcpy(b, &value, sizeof(T));
  if constexpr (std::endian::native == std::endian::big) std::reverse(b, b + sizeof(T));
  out.append(b, sizeof(T));
}

// VTK's blocked zlib layout, UInt64 header and compressed blocks base64-encoded apart.
std::string zlib_base64(std::string_view bytes) {
  const size_t num_blocks = (bytes.size() + kWriteBlockSize - 1) / kWriteBlockSize;
  std::string header, blocks;
  append_little_endian<uint64_t>(header, num_blocks);
  append_little_endian<uint64_t>(header, kWriteBlockSize);
  append_little_endian<uint64_t>(header, bytes.size() - (num_blocks ? (num_blocks - 1) * kWriteBlockSize : 0));
  for (size_t b = 0; b < num_blocks; ++b) {
    const std::string_view block = bytes.substr(b * kWriteBlockSize, kWriteBlockSize);
    uLongf size = compressBound(static_cast<uLong>(block.size()));
    std::string packed(size, '\0');
    if (compress2(reinterpret_cast<Bytef*>(packed.data()), &size, reinterpret_cast<const Bytef*>(block.data()),
                  static_cast<uLong>(block.size()), Z_DEFAULT_COMPRESSION) != Z_OK)
      throw std::runtime_error("zlib compression failed");
    append_little_endian<uint64_t>(header, size);
    blocks.append(packed, 0, size);
  }
  return base64_encode(header) + base64_encode(blocks);
}

void write_array(std::ostream& out, const char* type, const std::string& name, Eigen::Index components,
                 const std::string& bytes) {
  out << "        <DataArray type=\"" << type << "\" Name=\"" << xml_escaped(name)
      << "\" NumberOfComponents=\"" << components << "\" format=\"binary\">\n          "
      << zlib_base64(bytes) << "\n        </DataArray>\n";
}

std::string row_major_doubles(const Eigen::MatrixXd& values) {
  std::string bytes;
  bytes.reserve(static_cast<size_t>(values.size()) * 8);
  for (Eigen::Index r = 0; r < values.rows(); ++r)
    for (Eigen::Index c = 0; c < values.cols(); ++c) append_little_endian<double>(bytes, values(r, c));
  return bytes;
}

void write_data_section(std::ostream& out, const char* tag, const std::vector<DataArray>& arrays) {
  if (arrays.empty()) return;
  out << "      <" << tag << ">\n";
  for (const DataArray& a : arrays) write_array(out, "Float64", a.name, a.values.cols(), row_major_doubles(a.values));
  out << "      </" << tag << ">\n";
}

void check_rows(const std::string& path, const std::vector<DataArray>& arrays, Eigen::Index rows, const char* what) {
  for (const DataArray& a : arrays)
    if (a.values.rows() != rows || a.values.cols() < 1)
      throw std::invalid_argument(path + ": " + what + " array '" + a.name + "' is " + std::to_string(a.values.rows()) +
                                  " by " + std::to_string(a.values.cols()) + ", expected " + std::to_string(rows) +
                                  " rows and at least one column");
}

void write_vtu_stream(std::ostream& out, const MeshFile& file) {
  const TetMesh& mesh = file.mesh;
  std::string connectivity, offsets, types;
  for (Eigen::Index t = 0; t < mesh.T.rows(); ++t) {
    for (int k = 0; k < 4; ++k) append_little_endian<int64_t>(connectivity, mesh.T(t, k));
    append_little_endian<int64_t>(offsets, 4 * (t + 1));
    append_little_endian<uint8_t>(types, 10);
  }
  out << "<?xml version=\"1.0\"?>\n"
      << "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" "
         "header_type=\"UInt64\" compressor=\"vtkZLibDataCompressor\">\n"
      << "  <UnstructuredGrid>\n"
      << "    <Piece NumberOfPoints=\"" << mesh.V.rows() << "\" NumberOfCells=\"" << mesh.T.rows() << "\">\n";
  write_data_section(out, "PointData", file.point_data);
  write_data_section(out, "CellData", file.cell_data);
  out << "      <Points>\n";
  write_array(out, "Float64", "Points", 3, row_major_doubles(mesh.V));
  out << "      </Points>\n      <Cells>\n";
  write_array(out, "Int64", "connectivity", 1, connectivity);
  write_array(out, "Int64", "offsets", 1, offsets);
  write_array(out, "UInt8", "types", 1, types);
  out << "      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n";
}

}  // namespace

MeshFile read_vtu(const std::string& path) { return VtuReader(path).read(); }

void write_vtu(const std::string& path, const MeshFile& file) {
  check_rows(path, file.point_data, file.mesh.V.rows(), "point data");
  check_rows(path, file.cell_data, file.mesh.T.rows(), "cell data");
  write_atomically(path, [&](std::ostream& out) { write_vtu_stream(out, file); });
}

}  // namespace ballmap::detail
