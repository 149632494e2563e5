// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/io/spline_vts.h"

#include <bit>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <ostream>
#include <stdexcept>

#include <Eigen/LU>

#include "ballmap/io/atomic_write.h"
#include "base64.h"
#include "xml_scan.h"

namespace ballmap {

namespace {

struct NamedArray {
  std::string name;
  int components;
  std::vector<double> values;  // row by row
};

// A Float64 DataArray: base64 of a UInt64 byte count and the values, in the machine's order.
void write_data_array(std::ostream& out, const NamedArray& a) {
  const uint64_t bytes = a.values.size() * sizeof(double);
  std::string raw(sizeof bytes + bytes, '\0');
  std::memcpy(raw.data(), &bytes, sizeof bytes);
  if (bytes) std::memcpy(raw.data() + sizeof bytes, a.values.data(), bytes);
  out << "        <DataArray type=\"Float64\" Name=\"" << detail::xml_escaped(a.name) << "\" NumberOfComponents=\""
      << a.components << "\" format=\"binary\">\n          " << detail::base64_encode(raw) << "\n        </DataArray>\n";
}

// A StructuredGrid of n[0] x n[1] x n[2] points (x fastest) with point data.
void write_vts(const std::string& path, const std::array<int, 3>& n, const std::vector<double>& xyz,
               const std::vector<NamedArray>& point_data) {
  write_atomically(path, [&](std::ostream& out) {
    const std::string extent = "0 " + std::to_string(n[0] - 1) + " 0 " + std::to_string(n[1] - 1) + " 0 " +
                               std::to_string(n[2] - 1);
    out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"StructuredGrid\" version=\"1.0\" byte_order=\""
        << (std::endian::native == std::endian::little ? "LittleEndian" : "BigEndian")
        << "\" header_type=\"UInt64\">\n  <StructuredGrid WholeExtent=\"" << extent << "\">\n    <Piece Extent=\""
        << extent << "\">\n";
    if (!point_data.empty()) {
      out << "      <PointData Scalars=\"" << detail::xml_escaped(point_data[0].name) << "\">\n";
      for (const NamedArray& a : point_data) write_data_array(out, a);
      out << "      </PointData>\n";
    }
    out << "      <Points>\n";
    write_data_array(out, {"Points", 3, xyz});
    out << "      </Points>\n    </Piece>\n  </StructuredGrid>\n</VTKFile>\n";
  });
}

void write_pvd(const std::string& path, const std::vector<std::string>& files) {
  write_atomically(path, [&](std::ostream& out) {
    out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n  <Collection>\n";
    for (size_t i = 0; i < files.size(); ++i)
      out << "    <DataSet timestep=\"0\" group=\"\" part=\"" << i << "\" file=\""
          << detail::xml_escaped(std::filesystem::path(files[i]).filename().string()) << "\"/>\n";
    out << "  </Collection>\n</VTKFile>\n";
  });
}

}  // namespace

std::vector<std::string> write_spline_vts(const std::string& pvd_path, const Multipatch& mp,
                                          const SplineVtsOptions& opts) {
  if (mp.patches.empty()) throw std::invalid_argument(pvd_path + ": no patches to write");
  if (opts.samples_per_element < 1) throw std::invalid_argument(pvd_path + ": samples_per_element must be >= 1");
  const std::filesystem::path pvd(pvd_path);
  const std::string stem = (pvd.parent_path() / pvd.stem()).string();
  std::vector<std::string> patch_files, net_files;
  for (size_t p = 0; p < mp.patches.size(); ++p) {
    const TensorVolume& V = mp.patches[p];
    std::array<std::vector<double>, 3> t;
    std::array<int, 3> n{};
    for (int d = 0; d < 3; ++d) {
      t[d] = sample_parameters(V.bases[d], opts.samples_per_element);
      n[d] = static_cast<int>(t[d].size());
    }
    const size_t count = static_cast<size_t>(n[0]) * n[1] * n[2];
    std::vector<double> xyz;
    xyz.reserve(3 * count);
    NamedArray det{"detJ", 1, {}}, scaled{"scaled_jacobian", 1, {}}, error{"error", 1, {}};
    RowMatrixX3d params(count, 3), points(count, 3);
    for (int k = 0; k < n[2]; ++k)
      for (int j = 0; j < n[1]; ++j)
        for (int i = 0; i < n[0]; ++i) {
          const Eigen::Vector3d uvw(t[0][i], t[1][j], t[2][k]);
          Eigen::Vector3d x;
          const Eigen::Matrix3d J = V.jacobian(uvw, &x);
          xyz.insert(xyz.end(), {x[0], x[1], x[2]});
          const double d = J.determinant();
          const double norms = J.col(0).norm() * J.col(1).norm() * J.col(2).norm();
          det.values.push_back(d);
          scaled.values.push_back(norms > 0 ? d / norms : 0.0);
          params.row(det.values.size() - 1) = uvw.transpose();
          points.row(det.values.size() - 1) = x.transpose();
        }
    std::vector<NamedArray> data{std::move(det), std::move(scaled)};
    if (opts.error) {
      error.values = opts.error(static_cast<int>(p), params, points);
      if (error.values.size() != count)
        throw std::invalid_argument("spline vts: the error function gave " + std::to_string(error.values.size()) +
                                    " values for " + std::to_string(count) + " samples of patch " + std::to_string(p));
      data.push_back(std::move(error));
    }
    patch_files.push_back(stem + "-patch" + std::to_string(p) + ".vts");
    write_vts(patch_files.back(), n, xyz, data);

    std::vector<double> net(V.control.rows() * 3);
    for (Eigen::Index r = 0; r < V.control.rows(); ++r)
      for (int c = 0; c < 3; ++c) net[3 * r + c] = V.control(r, c);
    net_files.push_back(stem + "-net" + std::to_string(p) + ".vts");
    write_vts(net_files.back(), {V.count(0), V.count(1), V.count(2)}, net, {});
  }
  write_pvd(pvd_path, patch_files);
  write_pvd(stem + "-net.pvd", net_files);
  std::vector<std::string> written = patch_files;
  written.insert(written.end(), net_files.begin(), net_files.end());
  written.push_back(pvd_path);
  written.push_back(stem + "-net.pvd");
  return written;
}

}  // namespace ballmap
