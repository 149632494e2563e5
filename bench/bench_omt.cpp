// SPDX-License-Identifier: GPL-3.0-or-later
// Benchmark of the semi-discrete OMT (Alg. 3) on real models. A .vtu written by `ballmap map` gives
// the harmonic image (Alg. 3's real input) and the source with its masses (eq. 28); any other mesh
// is normalized and mapped into the ball by x ↦ x / max|x|. Per-iteration lines go to stderr.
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

const Eigen::MatrixXd* point_data(const ballmap::MeshFile& file, const std::string& name) {
  for (const ballmap::DataArray& a : file.point_data)
    if (a.name == name && a.values.cols() == 3) return &a.values;
  return nullptr;
}

// The points and masses of one model: the harmonic image and the source's masses from a map
// output, or the normalized mesh scaled into the ball.
void omt_input(const std::string& path, ballmap::RowMatrixX3d& P, Eigen::VectorXd& A) {
  ballmap::MeshFile file = ballmap::read_mesh(path);
  const Eigen::MatrixXd* harmonic = point_data(file, "harmonic");
  const Eigen::MatrixXd* source = point_data(file, "source");
  if (harmonic && source) {
    P = *harmonic;
    file.mesh.V = *source;
    A = ballmap::vertex_masses(file.mesh);
    return;
  }
  const ballmap::TetMesh mesh = ballmap::normalized(file.mesh);
  P = mesh.V / mesh.V.rowwise().norm().maxCoeff();
  A = ballmap::vertex_masses(mesh);
}

}  // namespace

int main(int argc, char** argv) {
  std::printf("| model | points | iterations | evaluations (reused triangulations) | time (s) | triangulation | cells "
              "| solve | max rel | rms rel | empty | min step |\n"
              "|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (int i = 1; i < argc; ++i) {
    try {
      ballmap::RowMatrixX3d P;
      Eigen::VectorXd A;
      omt_input(argv[i], P, A);
      const ballmap::OmtResult r = ballmap::semi_discrete_omt(P, A, {}, [](const ballmap::OmtIteration& it) {
        std::fprintf(stderr, "  iteration %2d  step %.3g  max rel %.3e  rms rel %.3e  %.2f s\n", it.iteration, it.step,
                     it.max_rel_error, it.rms_rel_error, it.seconds);
      });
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
