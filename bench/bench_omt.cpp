// SPDX-License-Identifier: GPL-3.0-or-later
// Benchmark of the semi-discrete OMT (Alg. 3) on real models: the vertices of each mesh given on the
// command line, normalized, with masses eq. 28, mapped into the ball by x ↦ x / max|x|.
#include <cstdio>
#include <exception>
#include <string>

#include <Eigen/Core>

#include "ballmap/core/geometry.h"
#include "ballmap/core/normalize.h"
#include "ballmap/io/mesh_io.h"
#include "ballmap/param/omt.h"

namespace {

std::string model_name(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  const std::string file = slash == std::string::npos ? path : path.substr(slash + 1);
  return file.substr(0, file.find_last_of('.'));
}

}  // namespace

int main(int argc, char** argv) {
  std::printf("| model | points | iterations | evaluations (reused triangulations) | time (s) | triangulation | cells "
              "| solve | max rel | rms rel | empty | min step |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (int i = 1; i < argc; ++i) {
    try {
      const ballmap::TetMesh mesh = ballmap::normalized(ballmap::read_mesh(argv[i]).mesh);
      const ballmap::RowMatrixX3d P = mesh.V / mesh.V.rowwise().norm().maxCoeff();
      const ballmap::OmtResult r = ballmap::semi_discrete_omt(P, ballmap::vertex_masses(mesh));
      double min_step = 1;
      for (const ballmap::OmtIteration& it : r.history)
        if (it.iteration > 0 && it.step < min_step) min_step = it.step;
      std::printf("| %s | %d | %d | %d (%d) | %.2f | %.2f | %.2f | %.2f | %.1e | %.1e | %d | %g |\n",
                  model_name(argv[i]).c_str(), static_cast<int>(P.rows()), r.iterations, r.evaluations, r.reused_triangulations, r.seconds,
                  r.triangulation_seconds, r.cells_seconds, r.solve_seconds, r.max_rel_error, r.rms_rel_error,
                  r.empty_cells, min_step);
      std::fflush(stdout);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s: %s\n", argv[i], e.what());
      return 1;
    }
  }
  return 0;
}
