// SPDX-License-Identifier: GPL-3.0-or-later
// Tests of the VTK readers and writer: legacy .vtk (ASCII, binary, 5.1 layout) and .vtu
// (ascii, base64, appended raw/base64, zlib), round trips, mixed cells, and bad input.
#include <gtest/gtest.h>
#include <unistd.h>
#include <zlib.h>

#include <bit>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "ballmap/core/error.h"
#include "ballmap/io/mesh_io.h"

namespace fs = std::filesystem;
using ballmap::DataArray;
using ballmap::InputError;
using ballmap::MeshFile;

namespace {

class VtkIo : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("ballmap_test_io_vtk_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write(const std::string& name, const std::string& contents) const {
    const std::string path = (dir_ / name).string();
    std::ofstream(path, std::ios::binary) << contents;
    return path;
  }

  // Reads contents saved as `name` and expects an InputError whose message has every word.
  void expect_fault(const std::string& name, const std::string& contents, std::initializer_list<const char*> words) {
    const std::string path = write(name, contents);
    try {
      ballmap::read_mesh(path);
      ADD_FAILURE() << name << ": no InputError; expected one with '" << *words.begin() << "'";
    } catch (const InputError& e) {
      for (const char* w : words) EXPECT_NE(std::string(e.what()).find(w), std::string::npos) << e.what();
    }
  }

  // Reading must succeed or throw InputError, never anything else.
  void expect_read_or_input_error(const std::string& name, const std::string& contents) {
    const std::string path = write(name, contents);
    try {
      ballmap::read_mesh(path);
    } catch (const InputError&) {
    } catch (const std::exception& e) {
      ADD_FAILURE() << name << " (" << contents.size() << " bytes): " << typeid(e).name() << ": " << e.what();
    }
  }

  fs::path dir_;
};

// --- building files ---

template <class T>
std::string bytes_of(std::initializer_list<T> values, bool big_endian) {
  std::string out;
  for (T v : values) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if (big_endian != (std::endian::native == std::endian::big)) std::reverse(b, b + sizeof(T));
    out.append(b, sizeof(T));
  }
  return out;
}

std::string be32(std::initializer_list<int32_t> v) { return bytes_of<int32_t>(v, true); }
std::string le32(std::initializer_list<uint32_t> v) { return bytes_of<uint32_t>(v, false); }

std::string base64(const std::string& bytes) {
  static const char* abc = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < bytes.size(); i += 3) {
    uint32_t w = 0;
    const size_t n = std::min<size_t>(3, bytes.size() - i);
    for (size_t k = 0; k < 3; ++k) w = w << 8 | (k < n ? static_cast<unsigned char>(bytes[i + k]) : 0);
    for (size_t k = 0; k < 4; ++k) out += k <= n ? abc[(w >> (18 - 6 * k)) & 63] : '=';
  }
  return out;
}

std::string zlib_compress(const std::string& bytes) {
  uLongf size = compressBound(static_cast<uLong>(bytes.size()));
  std::string out(size, '\0');
  compress(reinterpret_cast<Bytef*>(out.data()), &size, reinterpret_cast<const Bytef*>(bytes.data()),
           static_cast<uLong>(bytes.size()));
  out.resize(size);
  return out;
}

// Five points, two positively oriented tets sharing the face (1, 2, 3), a triangle and a vertex.
const double kPoints[5][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}};
const int kTets[2][4] = {{0, 1, 2, 3}, {1, 4, 2, 3}};

void expect_two_tets(const MeshFile& f) {
  ASSERT_EQ(f.mesh.num_vertices(), 5);
  ASSERT_EQ(f.mesh.num_tets(), 2);
  for (int i = 0; i < 5; ++i)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(f.mesh.V(i, k), kPoints[i][k]);
  for (int t = 0; t < 2; ++t)
    for (int k = 0; k < 4; ++k) EXPECT_EQ(f.mesh.T(t, k), kTets[t][k]);
}

std::string legacy_points_ascii() { return "POINTS 5 float\n0 0 0  1 0 0  0 1 0\n0 0 1  1 1 1\n"; }

const char* kLegacyMixedAscii =
    "# vtk DataFile Version 2.0\n"
    "mixed cells\n"
    "ASCII\n"
    "DATASET UNSTRUCTURED_GRID\n"
    "POINTS 5 double\n0 0 0 1 0 0 0 1 0 0 0 1 1 1 1\n"
    "CELLS 4 16\n"
    "1 4\n"
    "4 0 1 2 3\n"
    "3 0 1 2\n"
    "4 1 4 2 3\n"
    "CELL_TYPES 4\n1\n10\n5\n10\n"
    "CELL_DATA 4\n"
    "SCALARS region int 1\n"
    "LOOKUP_TABLE default\n"
    "7 8 9 10\n"
    "POINT_DATA 5\n"
    "VECTORS velocity float\n"
    "0 0 0 1 0 0 0 2 0 0 0 3 4 4 4\n"
    "FIELD FieldData 1\n"
    "temperature 1 5 double\n"
    "10 11 12 13 14\n";

std::string legacy_binary_old_layout() {
  std::string f = "# vtk DataFile Version 3.0\nbinary\nBINARY\nDATASET UNSTRUCTURED_GRID\nPOINTS 5 double\n";
  for (const auto& p : kPoints) f += bytes_of<double>({p[0], p[1], p[2]}, true);
  f += "\nCELLS 3 14\n" + be32({4, 0, 1, 2, 3}) + be32({3, 1, 2, 3}) + be32({4, 1, 4, 2, 3});
  f += "\nCELL_TYPES 3\n" + be32({10, 5, 10});
  f += "\nCELL_DATA 3\nSCALARS id int\nLOOKUP_TABLE default\n" + be32({1, 2, 3}) + "\n";
  return f;
}

std::string legacy_51(bool binary) {
  std::string f = std::string("# vtk DataFile Version 5.1\nvtk output\n") + (binary ? "BINARY" : "ASCII") +
                  "\nDATASET UNSTRUCTURED_GRID\n";
  if (binary) {
    f += "POINTS 5 float\n";
    for (const auto& p : kPoints)
      f += bytes_of<float>({static_cast<float>(p[0]), static_cast<float>(p[1]), static_cast<float>(p[2])}, true);
    f += "\nMETADATA\nINFORMATION 1\nNAME L2_NORM_RANGE LOCATION vtkDataArray\nDATA 2 0 1.73205\n\n";
    f += "CELLS 4 11\nOFFSETS vtktypeint64\n" + bytes_of<int64_t>({0, 4, 7, 11}, true);
    f += "\nCONNECTIVITY vtktypeint64\n" + bytes_of<int64_t>({0, 1, 2, 3, 1, 2, 3, 1, 4, 2, 3}, true);
    f += "\nCELL_TYPES 3\n" + be32({10, 5, 10}) + "\n";
    f += "CELL_DATA 3\nFIELD FieldData 1\nquality 2 3 double\n" + bytes_of<double>({1, 2, 3, 4, 5, 6}, true) + "\n";
  } else {
    f += legacy_points_ascii();
    f += "METADATA\nINFORMATION 0\n\n";
    f += "CELLS 4 11\nOFFSETS vtktypeint64\n0 4 7 11\nCONNECTIVITY vtktypeint64\n0 1 2 3\n1 2 3\n1 4 2 3\n";
    f += "CELL_TYPES 3\n10\n5\n10\n";
    f += "CELL_DATA 3\nFIELD FieldData 1\nquality 2 3 double\n1 2 3 4 5 6\n";
  }
  return f;
}

// A .vtu with the given <VTKFile> attributes, DataArrays and optional AppendedData.
std::string vtu(const std::string& file_attributes, const std::string& points, const std::string& cells,
                const std::string& extra = "", const std::string& appended = "") {
  return "<?xml version=\"1.0\"?>\n<!-- test file -->\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" " +
         file_attributes + ">\n<UnstructuredGrid>\n<Piece NumberOfPoints=\"5\" NumberOfCells=\"3\">\n<Points>\n" +
         points + "</Points>\n<Cells>\n" + cells + "</Cells>\n" + extra + "</Piece>\n</UnstructuredGrid>\n" +
         appended + "</VTKFile>\n";
}

const char* kAsciiPoints =
    "<DataArray type=\"Float64\" Name=\"Points\" NumberOfComponents=\"3\" format=\"ascii\">\n"
    "<InformationKey name=\"L2_NORM_RANGE\" location=\"vtkDataArray\" length=\"2\">\n"
    "<Value index=\"0\">0</Value><Value index=\"1\">1.7</Value>\n</InformationKey>\n"
    "0 0 0 1 0 0 0 1 0 0 0 1 1 1 1\n</DataArray>\n";
const char* kAsciiCells =
    "<DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">0 1 2 3  1 2 3  1 4 2 3</DataArray>\n"
    "<DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">4 7 11</DataArray>\n"
    "<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">10 5 10</DataArray>\n";

std::string points_bytes(bool big_endian) {
  std::string b;
  for (const auto& p : kPoints) b += bytes_of<double>({p[0], p[1], p[2]}, big_endian);
  return b;
}
std::string connectivity_bytes(bool be) { return bytes_of<int64_t>({0, 1, 2, 3, 1, 2, 3, 1, 4, 2, 3}, be); }
std::string offsets_bytes(bool be) { return bytes_of<int64_t>({4, 7, 11}, be); }
std::string types_bytes() { return bytes_of<uint8_t>({10, 5, 10}, false); }

std::string data_array(const char* type, const char* name, int components, const std::string& format_and_body) {
  return std::string("<DataArray type=\"") + type + "\" Name=\"" + name + "\" NumberOfComponents=\"" +
         std::to_string(components) + "\" " + format_and_body + "</DataArray>\n";
}

// Inline base64, uncompressed: UInt32 header and data encoded together.
std::string vtu_base64_inline() {
  auto inline64 = [](const std::string& b) {
    return "format=\"binary\">" + base64(le32({static_cast<uint32_t>(b.size())}) + b);
  };
  return vtu("byte_order=\"LittleEndian\"", data_array("Float64", "Points", 3, inline64(points_bytes(false))),
             data_array("Int64", "connectivity", 1, inline64(connectivity_bytes(false))) +
                 data_array("Int64", "offsets", 1, inline64(offsets_bytes(false))) +
                 data_array("UInt8", "types", 1, inline64(types_bytes())),
             "<CellData>\n" + data_array("Float32", "q", 1, inline64(bytes_of<float>({1.5f, 2.5f, 3.5f}, false))) +
                 "</CellData>\n");
}

// Appended raw data, UInt64 headers, big-endian.
std::string vtu_appended_raw() {
  std::string blob;
  std::vector<size_t> offsets;
  for (const std::string& b : {points_bytes(true), connectivity_bytes(true), offsets_bytes(true), types_bytes()}) {
    offsets.push_back(blob.size());
    blob += bytes_of<uint64_t>({b.size()}, true) + b;
  }
  auto at = [&](int i) { return "format=\"appended\" offset=\"" + std::to_string(offsets[i]) + "\">"; };
  return vtu("byte_order=\"BigEndian\" header_type=\"UInt64\"", data_array("Float64", "Points", 3, at(0)),
             data_array("Int64", "connectivity", 1, at(1)) + data_array("Int64", "offsets", 1, at(2)) +
                 data_array("UInt8", "types", 1, at(3)),
             "", "<AppendedData encoding=\"raw\">\n   _" + blob + "\n</AppendedData>\n");
}

// Appended base64: each array's header and data encoded apart, as VTK does.
std::string vtu_appended_base64() {
  std::string text;
  std::vector<size_t> offsets;
  for (const std::string& b : {points_bytes(false), connectivity_bytes(false), offsets_bytes(false), types_bytes()}) {
    offsets.push_back(text.size());
    text += base64(le32({static_cast<uint32_t>(b.size())})) + base64(b);
  }
  auto at = [&](int i) { return "format=\"appended\" offset=\"" + std::to_string(offsets[i]) + "\"/>\n<!-- -->"; };
  auto array = [&](const char* type, const char* name, int comps, int i) {
    return std::string("<DataArray type=\"") + type + "\" Name=\"" + name + "\" NumberOfComponents=\"" +
           std::to_string(comps) + "\" " + at(i) + "\n";
  };
  return vtu("byte_order=\"LittleEndian\"", array("Float64", "Points", 3, 0),
             array("Int64", "connectivity", 1, 1) + array("Int64", "offsets", 1, 2) + array("UInt8", "types", 1, 3),
             "", "<AppendedData encoding=\"base64\">\n   _" + text + "\n</AppendedData>\n");
}

// Inline zlib with UInt32 headers, the points split into two blocks of 64 bytes.
std::string vtu_zlib_inline() {
  auto zlib64 = [](const std::string& b, uint32_t block) {
    std::vector<std::string> packed;
    for (size_t i = 0; i < b.size(); i += block) packed.push_back(zlib_compress(b.substr(i, block)));
    std::string header = le32({static_cast<uint32_t>(packed.size()), block,
                               static_cast<uint32_t>(b.size() - (packed.size() - 1) * block)});
    std::string data;
    for (const std::string& p : packed) {
      header += le32({static_cast<uint32_t>(p.size())});
      data += p;
    }
    return "format=\"binary\">\n  " + base64(header) + base64(data) + "\n";
  };
  return vtu("byte_order=\"LittleEndian\" compressor=\"vtkZLibDataCompressor\"",
             data_array("Float64", "Points", 3, zlib64(points_bytes(false), 64)),
             data_array("Int64", "connectivity", 1, zlib64(connectivity_bytes(false), 32768)) +
                 data_array("Int64", "offsets", 1, zlib64(offsets_bytes(false), 32768)) +
                 data_array("UInt8", "types", 1, zlib64(types_bytes(), 32768)));
}

MeshFile sample_mesh(int num_points) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-10, 10);
  MeshFile f;
  f.mesh.V.resize(num_points, 3);
  for (int i = 0; i < num_points; ++i)
    for (int k = 0; k < 3; ++k) f.mesh.V(i, k) = u(rng);
  f.mesh.V(0, 0) = 1.0 / 3.0;
  f.mesh.V(0, 1) = -0.0;
  f.mesh.V(0, 2) = 5e-324;
  const int num_tets = num_points - 3;
  f.mesh.T.resize(num_tets, 4);
  for (int t = 0; t < num_tets; ++t) f.mesh.T.row(t) << t, t + 1, t + 2, t + 3;
  f.point_data.push_back({"temperature", Eigen::MatrixXd::Random(num_points, 1)});
  f.point_data.push_back({"velocity <&\"x\">", Eigen::MatrixXd::Random(num_points, 3)});
  f.cell_data.push_back({"region", Eigen::MatrixXd::Random(num_tets, 1)});
  return f;
}

void expect_identical(const MeshFile& a, const MeshFile& b) {
  ASSERT_EQ(a.mesh.V.rows(), b.mesh.V.rows());
  EXPECT_EQ(std::memcmp(a.mesh.V.data(), b.mesh.V.data(), sizeof(double) * a.mesh.V.size()), 0);
  EXPECT_EQ(a.mesh.T, b.mesh.T);
  auto same = [](const std::vector<DataArray>& x, const std::vector<DataArray>& y) {
    ASSERT_EQ(x.size(), y.size());
    for (size_t i = 0; i < x.size(); ++i) {
      EXPECT_EQ(x[i].name, y[i].name);
      EXPECT_EQ(x[i].values, y[i].values) << x[i].name;
    }
  };
  same(a.point_data, b.point_data);
  same(a.cell_data, b.cell_data);
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return at == std::string::npos ? s : s.replace(at, from.size(), to);
}

}  // namespace

TEST_F(VtkIo, VtuRoundTripIsExact) {
  for (int n : {5, 6000}) {  // 6000 points: several zlib blocks per array
    const MeshFile original = sample_mesh(n);
    const std::string path = (dir_ / "round.vtu").string();
    ballmap::write_mesh(path, original);
    expect_identical(original, ballmap::read_mesh(path));
  }
  EXPECT_FALSE(fs::exists((dir_ / "round.vtu.tmp").string()));
}

TEST_F(VtkIo, LegacyAsciiDropsOtherCellsAndKeepsData) {
  const MeshFile f = ballmap::read_mesh(write("mixed.vtk", kLegacyMixedAscii));
  expect_two_tets(f);
  ASSERT_EQ(f.notes.size(), 1u);
  EXPECT_EQ(f.notes[0], "dropped 1 vertex, 1 triangle; kept 2 tetrahedra");
  ASSERT_EQ(f.cell_data.size(), 1u);
  EXPECT_EQ(f.cell_data[0].name, "region");
  EXPECT_EQ(f.cell_data[0].values(0, 0), 8);
  EXPECT_EQ(f.cell_data[0].values(1, 0), 10);
  ASSERT_EQ(f.point_data.size(), 2u);
  EXPECT_EQ(f.point_data[0].name, "velocity");
  EXPECT_EQ(f.point_data[0].values.cols(), 3);
  EXPECT_EQ(f.point_data[0].values(2, 1), 2);
  EXPECT_EQ(f.point_data[1].name, "temperature");
  EXPECT_EQ(f.point_data[1].values(4, 0), 14);
}

TEST_F(VtkIo, LegacyBinaryOldLayout) {
  const MeshFile f = ballmap::read_mesh(write("binary.vtk", legacy_binary_old_layout()));
  expect_two_tets(f);
  EXPECT_EQ(f.notes.at(0), "dropped 1 triangle; kept 2 tetrahedra");
  ASSERT_EQ(f.cell_data.size(), 1u);
  EXPECT_EQ(f.cell_data[0].values(1, 0), 3);
}

TEST_F(VtkIo, Legacy51AsciiAndBinary) {
  for (bool binary : {false, true}) {
    const MeshFile f = ballmap::read_mesh(write("v51.vtk", legacy_51(binary)));
    expect_two_tets(f);
    ASSERT_EQ(f.cell_data.size(), 1u);
    EXPECT_EQ(f.cell_data[0].name, "quality");
    EXPECT_EQ(f.cell_data[0].values.cols(), 2);
    EXPECT_EQ(f.cell_data[0].values(1, 0), 5);
    EXPECT_EQ(f.cell_data[0].values(1, 1), 6);
  }
}

TEST_F(VtkIo, LegacyQuadraticTetKeepsCorners) {
  const std::string file =
      "# vtk DataFile Version 4.2\nq\nASCII\nDATASET UNSTRUCTURED_GRID\n" + legacy_points_ascii() +
      "CELLS 2 16\n4 0 1 2 3\n10 1 4 2 3 0 0 0 0 0 0\nCELL_TYPES 2\n10 24\n";
  const MeshFile f = ballmap::read_mesh(write("quadratic.vtk", file));
  expect_two_tets(f);
  EXPECT_EQ(f.notes.at(0), "kept 2 tetrahedra (only the 4 corner nodes of 1 quadratic tetrahedron)");
}

TEST_F(VtkIo, VtuAscii) {
  const std::string extra =
      "<PointData>\n<DataArray type=\"Int32\" Name=\"id\" format=\"ascii\">5 6 7 8 9</DataArray>\n</PointData>\n";
  const MeshFile f = ballmap::read_mesh(write("ascii.vtu", vtu("", kAsciiPoints, kAsciiCells, extra)));
  expect_two_tets(f);
  EXPECT_EQ(f.notes.at(0), "dropped 1 triangle; kept 2 tetrahedra");
  ASSERT_EQ(f.point_data.size(), 1u);
  EXPECT_EQ(f.point_data[0].values(4, 0), 9);
}

TEST_F(VtkIo, VtuBase64Inline) {
  const MeshFile f = ballmap::read_mesh(write("base64.vtu", vtu_base64_inline()));
  expect_two_tets(f);
  ASSERT_EQ(f.cell_data.size(), 1u);
  EXPECT_EQ(f.cell_data[0].values(0, 0), 1.5);
  EXPECT_EQ(f.cell_data[0].values(1, 0), 3.5);
}

TEST_F(VtkIo, VtuAppendedRawBigEndian) { expect_two_tets(ballmap::read_mesh(write("raw.vtu", vtu_appended_raw()))); }

TEST_F(VtkIo, VtuAppendedBase64) { expect_two_tets(ballmap::read_mesh(write("a64.vtu", vtu_appended_base64()))); }

TEST_F(VtkIo, VtuZlibBlocks) { expect_two_tets(ballmap::read_mesh(write("zlib.vtu", vtu_zlib_inline()))); }

TEST_F(VtkIo, VtuFaults) {
  expect_fault("text.vtu", "hello world\n", {"not an XML file"});
  expect_fault("poly.vtu", replaced(vtu("", kAsciiPoints, kAsciiCells), "UnstructuredGrid\" v", "PolyData\" v"),
               {"holds PolyData, not an UnstructuredGrid"});
  expect_fault("nopoints.vtu",
               replaced(replaced(vtu("", kAsciiPoints, kAsciiCells), "<Points>", "<Pts>"), "</Points>", "</Pts>"),
               {"no <Points>"});
  expect_fault("noconn.vtu", replaced(vtu("", kAsciiPoints, kAsciiCells), "connectivity", "conn"),
               {"no 'connectivity' DataArray"});
  expect_fault("fewpoints.vtu", replaced(vtu("", kAsciiPoints, kAsciiCells), "1 1 1\n", "1 1\n"),
               {"Points", "holds 14 values, expected 15"});
  expect_fault("cellcount.vtu", replaced(vtu("", kAsciiPoints, kAsciiCells), "NumberOfCells=\"3\"", "NumberOfCells=\"4\""),
               {"offsets", "expected NumberOfCells=4"});
  expect_fault("order.vtu", replaced(vtu("", kAsciiPoints, kAsciiCells), "4 7 11", "7 4 11"), {"out of order at cell 1"});
  expect_fault("end.vtu", replaced(vtu("", kAsciiPoints, kAsciiCells), "4 7 11", "4 7 12"),
               {"ends at 12", "connectivity holds 11"});
  expect_fault("range.vtu", replaced(vtu("", kAsciiPoints, kAsciiCells), "1 4 2 3", "1 5 2 3"),
               {"cell 2 uses point 5"});
  expect_fault("number.vtu", replaced(vtu("", kAsciiPoints, kAsciiCells), "0 1 0 0", "0 x 0 0"), {"'x'", "not a number"});
  expect_fault("type.vtu", replaced(vtu("", kAsciiPoints, kAsciiCells), "Float64", "Float65"), {"not a numeric type"});
  expect_fault("unclosed.vtu", replaced(vtu("", kAsciiPoints, kAsciiCells), "</Cells>", ""), {"end tag </Piece>"});
  expect_fault("truncated.vtu", vtu("", kAsciiPoints, kAsciiCells).substr(0, 200), {"truncated"});
  expect_fault("lzma.vtu", replaced(vtu_zlib_inline(), "vtkZLibDataCompressor", "vtkLZMADataCompressor"),
               {"vtkLZMADataCompressor"});
  std::string b64 = vtu_base64_inline();
  expect_fault("b64.vtu", b64.substr(0, b64.find("</DataArray>") - 8) + b64.substr(b64.find("</DataArray>")),
               {"Points", "declares 120 bytes", "truncated"});
  const size_t text = b64.find("format=\"binary\">") + 16;
  expect_fault("b64short.vtu", b64.substr(0, text + 3) + b64.substr(b64.find("</DataArray>")),
               {"Points", "truncated base64 data"});
  expect_fault("b64char.vtu", replaced(b64, "format=\"binary\">", "format=\"binary\">*"), {"invalid base64 character '*'"});
  std::string z = vtu_zlib_inline();
  const size_t body = z.find("format=\"binary\">\n  ") + 40;
  z[body] = z[body] == 'A' ? 'B' : 'A';
  expect_fault("zlib.vtu", z, {"Points", "zlib block"});
  std::string raw = vtu_appended_raw();
  expect_fault("rawsize.vtu", replaced(raw, std::string("_") + bytes_of<uint64_t>({120}, true),
                                       std::string("_") + bytes_of<uint64_t>({1ull << 60}, true)),
               {"Points", "declares 1152921504606846976 bytes"});
  expect_fault("offset.vtu", replaced(raw, "offset=\"0\"", "offset=\"99999\""), {"outside the appended data"});
}

TEST_F(VtkIo, LegacyFaults) {
  const std::string head = "# vtk DataFile Version 3.0\nt\nASCII\nDATASET UNSTRUCTURED_GRID\n";
  expect_fault("poly.vtk", "# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\nPOINTS 0 float\n",
               {"holds POLYDATA, not an UNSTRUCTURED_GRID tet mesh"});
  expect_fault("magic.vtk", "solid cube\n", {"not a VTK legacy file"});
  expect_fault("version.vtk", "# vtk DataFile Version 9.0\nt\nASCII\nDATASET UNSTRUCTURED_GRID\n", {"version 9.0"});
  expect_fault("mode.vtk", "# vtk DataFile Version 3.0\nt\nTEXT\n", {"expected ASCII or BINARY"});
  expect_fault("notypes.vtk", head + legacy_points_ascii() + "CELLS 1 5\n4 0 1 2 3\n", {"no CELL_TYPES"});
  expect_fault("nocells.vtk", head + legacy_points_ascii(), {"no CELLS"});
  expect_fault("count.vtk", head + legacy_points_ascii() + "CELLS 1 5\n4 0 1 2 3\nCELL_TYPES 2\n10 10\n",
               {"CELL_TYPES lists 2 cells, CELLS 1"});
  expect_fault("runs.vtk", head + legacy_points_ascii() + "CELLS 1 4\n4 0 1 2\nCELL_TYPES 1\n10\n",
               {"cell 0 runs past"});
  expect_fault("value.vtk", head + "POINTS 2 float\n0 0 0 1 y 0\n", {"line 6", "'y'"});
  expect_fault("short.vtk", head + "POINTS 5 float\n0 0 0\n", {"15 values announced", "truncated"});
  expect_fault("huge.vtk", head + "POINTS 99999999999 float\n0 0 0\n", {"larger than the file"});
  expect_fault("notets.vtk", head + legacy_points_ascii() + "CELLS 1 4\n3 0 1 2\nCELL_TYPES 1\n5\n",
               {"no tetrahedra", "1 triangle"});
  expect_fault("tetnodes.vtk", head + legacy_points_ascii() + "CELLS 1 4\n3 0 1 2\nCELL_TYPES 1\n10\n",
               {"cell 0 is a tetrahedron with 3 nodes"});
  expect_fault("keyword.vtk", head + legacy_points_ascii() + "BOGUS 3\n", {"unexpected 'bogus'"});
  expect_fault("pdrows.vtk", std::string(kLegacyMixedAscii) + "POINT_DATA 4\nSCALARS s float\n1 2 3 4\n",
               {"POINT_DATA has 4 rows for 5 points"});
  expect_fault("string.vtk", head + legacy_points_ascii() + "POINT_DATA 5\nFIELD f 1\nnames 1 5 string\n",
               {"string", "numeric arrays only"});
  const std::string binary = legacy_binary_old_layout();
  expect_fault("cut.vtk", binary.substr(0, binary.find("CELLS") + 20), {"binary values need", "truncated"});
  expect_fault("offsets.vtk", replaced(legacy_51(false), "0 4 7 11", "0 7 4 11"), {"OFFSETS are out of order"});
}

TEST_F(VtkIo, EveryTruncationFailsCleanly) {
  const std::string written = (dir_ / "w.vtu").string();
  ballmap::write_mesh(written, sample_mesh(5));
  const std::vector<std::pair<std::string, std::string>> files = {
      {"w.vtu", slurp(written)},          {"raw.vtu", vtu_appended_raw()},
      {"a64.vtu", vtu_appended_base64()}, {"zlib.vtu", vtu_zlib_inline()},
      {"b.vtk", legacy_binary_old_layout()}, {"a.vtk", kLegacyMixedAscii},
      {"b51.vtk", legacy_51(true)}};
  for (const auto& [name, contents] : files)
    for (size_t n = 0; n < contents.size(); ++n) expect_read_or_input_error("cut_" + name, contents.substr(0, n));
}

TEST_F(VtkIo, RandomBytesFailCleanly) {
  std::mt19937 rng(11);
  const std::vector<std::pair<std::string, std::string>> files = {
      {"raw.vtu", vtu_appended_raw()},   {"zlib.vtu", vtu_zlib_inline()},    {"a64.vtu", vtu_appended_base64()},
      {"b.vtk", legacy_binary_old_layout()}, {"b51.vtk", legacy_51(true)}, {"a.vtk", kLegacyMixedAscii}};
  for (const auto& [name, contents] : files) {
    for (int trial = 0; trial < 300; ++trial) {
      std::string mutated = contents;
      for (int k = 0; k < 1 + trial % 8; ++k) mutated[rng() % mutated.size()] = static_cast<char>(rng());
      expect_read_or_input_error("fuzz_" + name, mutated);
    }
    std::string noise(contents.size(), '\0');
    for (char& c : noise) c = static_cast<char>(rng());
    expect_read_or_input_error("noise_" + name, noise);
  }
}
