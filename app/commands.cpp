// SPDX-License-Identifier: GPL-3.0-or-later
#include "commands.h"

#include <iostream>

#include "ballmap/core/check.h"
#include "ballmap/core/summary.h"
#include "ballmap/examples/shapes.h"
#include "summary_json.h"

namespace ballmap::app {

void print_not_converged(const std::string& what) { std::cerr << "ballmap: did not converge: " << what << "\n"; }

MeshFile load_checked_mesh(const std::string& path, const SurfaceMeshingOptions& surface) {
  MeshFile file = read_mesh(path, surface);
  const CheckResult check = check_mesh(file.mesh, path, CheckOptions{file.index_base});
  // Notes only once the mesh is accepted: a rejected file gets its one-line fault alone.
  for (const std::string& note : file.notes) std::cerr << path << ": " << note << "\n";
  for (const std::string& warning : check.warnings) std::cerr << path << ": warning: " << warning << "\n";
  // Keep the point data of the vertices that survived the check.
  for (DataArray& a : file.point_data) {
    Eigen::MatrixXd kept(check.kept_vertices.size(), a.values.cols());
    for (size_t v = 0; v < check.kept_vertices.size(); ++v) kept.row(v) = a.values.row(check.kept_vertices[v]);
    a.values = std::move(kept);
  }
  return file;
}

int run_check(const std::string& in, const SurfaceMeshingOptions& surface) {
  const MeshFile file = load_checked_mesh(in, surface);
  std::cout << in << ": ok, a valid topological ball\n" << summary_to_text(summarize(file.mesh));
  return kExitOk;
}

int run_info(const std::string& in, const SurfaceMeshingOptions& surface, bool json) {
  const MeshFile file = load_checked_mesh(in, surface);
  const MeshSummary s = summarize(file.mesh);
  if (json) {
    nlohmann::json j = summary_to_json(s);
    j["file"] = in;
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << summary_to_text(s);
  }
  return kExitOk;
}

int run_convert(const std::string& in, const std::string& out, const SurfaceMeshingOptions& surface) {
  const MeshFile file = load_checked_mesh(in, surface);
  write_mesh(out, file);
  std::cerr << "wrote " << out << " (" << file.mesh.num_vertices() << " vertices, " << file.mesh.num_tets()
            << " tets)\n";
  return kExitOk;
}

int run_make_example(const std::string& name, const std::string& out, double size) {
  MeshFile file;
  file.mesh = make_example(name, size);
  write_mesh(out, file);
  std::cerr << "wrote " << out << " (example '" << name << "': " << file.mesh.num_vertices() << " vertices, "
            << file.mesh.num_tets() << " tets)\n";
  return kExitOk;
}

}  // namespace ballmap::app
