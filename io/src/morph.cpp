// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/io/morph.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "ballmap/core/distortion.h"
#include "ballmap/core/geometry.h"
#include "ballmap/io/atomic_write.h"
#include "ballmap/io/mesh_io.h"
#include "xml_scan.h"

namespace ballmap {

namespace {

// "base_0007.vtu": zero-padded to at least four digits, to as many as the last frame needs.
std::string frame_name(const std::string& base_name, int k, int frames) {
  const size_t digits = std::max<size_t>(4, std::to_string(frames - 1).size());
  const std::string index = std::to_string(k);
  return base_name + "_" + std::string(digits - index.size(), '0') + index + ".vtu";
}

// ParaView's collection format: one DataSet per frame, file names relative to the .pvd.
void write_collection(const std::string& path, const std::vector<std::string>& names) {
  write_atomically(path, [&](std::ostream& out) {
    out << "<?xml version=\"1.0\"?>\n"
           "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
           "  <Collection>\n";
    const int frames = static_cast<int>(names.size());
    for (int k = 0; k < frames; ++k) {
      char timestep[32];
      std::snprintf(timestep, sizeof timestep, "%.17g", static_cast<double>(k) / (frames - 1));
      out << "    <DataSet timestep=\"" << timestep << "\" group=\"\" part=\"0\" file=\"" << detail::xml_escaped(names[k]) << "\"/>\n";
    }
    out << "  </Collection>\n"
           "</VTKFile>\n";
  });
}

}  // namespace

MorphSequence write_morph_sequence(const std::string& dir, const std::string& base_name, const TetMesh& source,
                                   const RowMatrixX3d& ball, int frames) {
  if (frames < 2) throw std::invalid_argument("write_morph_sequence: needs at least 2 frames, got " + std::to_string(frames));
  if (base_name.empty()) throw std::invalid_argument("write_morph_sequence: empty base name");
  if (ball.rows() != source.V.rows())
    throw std::invalid_argument("write_morph_sequence: the ball image has " + std::to_string(ball.rows()) +
                                " vertices, the source " + std::to_string(source.V.rows()));
  std::filesystem::create_directories(dir);
  const std::filesystem::path folder(dir);
  const Eigen::VectorXd source_volume = tet_volumes(source);
  MorphSequence sequence;
  std::vector<std::string> names;
  MeshFile file;
  file.mesh.T = source.T;
  for (int k = 0; k < frames; ++k) {
    // t = k / (frames - 1); at t = 0 and t = 1 the blend is exactly the source and the ball.
    const double t = static_cast<double>(k) / (frames - 1);
    file.mesh.V = (1 - t) * source.V + t * ball;
    file.cell_data = {{"log_volume_ratio", log_volume_ratios(source, source_volume, file.mesh.V)}};
    names.push_back(frame_name(base_name, k, frames));
    sequence.frames.push_back((folder / names.back()).string());
    write_mesh(sequence.frames.back(), file);
  }
  sequence.collection = (folder / (base_name + ".pvd")).string();
  write_collection(sequence.collection, names);
  return sequence;
}

}  // namespace ballmap
