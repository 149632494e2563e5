// SPDX-License-Identifier: GPL-3.0-or-later
// ballmap_mfem_check MESH REFERENCE [--refinements R] [--poisson]: MFEM reads the MFEM NURBS file
// MESH (written by `ballmap fit --mfem`); its geometry is compared with the spline REFERENCE (G+Smo
// XML, read by ballmap) at >= 1000 points per patch, and its det J taken at level 0 (Gauss points
// and 7³ points per element) and after each of R (default 2) uniform refinements in MFEM (Gauss
// points), optionally with a Poisson solve per level. Prints one JSON object on stdout; exit status
// 0 if the max distance is <= 1e-10 of the diagonal and det J > 0 at every level, 3 if not, 2 on
// bad arguments or unreadable files.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <iostream>
#include <string>

#include <mfem.hpp>

#include "ballmap/io/gismo_xml.h"
#include "mfem_oracle.h"

using namespace ballmap;

namespace {

int patch_elements(const TensorVolume& V) {
  int n = 1;
  for (const BSplineBasis& b : V.bases) n *= static_cast<int>(b.breakpoints().size()) - 1;
  return n;
}

}  // namespace

int main(int argc, char** argv) {
  std::string mesh_path, reference_path;
  int refinements = 2;
  bool poisson = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--refinements" && i + 1 < argc) refinements = std::stoi(argv[++i]);
    else if (a == "--poisson") poisson = true;
    else if (mesh_path.empty()) mesh_path = a;
    else if (reference_path.empty()) reference_path = a;
    else mesh_path.clear(), reference_path.clear(), i = argc;
  }
  if (mesh_path.empty() || reference_path.empty() || refinements < 0) {
    std::cerr << "usage: ballmap_mfem_check MESH REFERENCE.xml [--refinements R] [--poisson]\n";
    return 2;
  }
  try {
    mfem::Mesh mesh = mfem_oracle::load(mesh_path);
    const Multipatch mp = read_gismo_xml(reference_path);
    int fewest = patch_elements(mp.patches.front());
    for (const TensorVolume& V : mp.patches) fewest = std::min(fewest, patch_elements(V));
    int n = 2;
    while (static_cast<long>(n) * n * n * fewest < 1000) ++n;
    const mfem_oracle::GeometryComparison g = mfem_oracle::compare_geometry(mesh, mp, n);
    const long fewest_points = *std::min_element(g.points_per_patch.begin(), g.points_per_patch.end());
    bool ok = g.max_distance <= 1e-10 * g.diagonal && fewest_points >= 1000;
    std::printf("{\"mesh\": \"%s\", \"reference\": \"%s\", \"patches\": %zu, \"fewest_points_per_patch\": %ld, "
                "\"max_distance\": %.3e, \"diagonal\": %.6g, \"max_distance_over_diagonal\": %.3e, \"levels\": [",
                mesh_path.c_str(), reference_path.c_str(), mp.patches.size(), fewest_points, g.max_distance, g.diagonal,
                g.max_distance / g.diagonal);
    for (int level = 0; level <= refinements; ++level) {
      if (level > 0) mesh.UniformRefinement();
      const mfem_oracle::JacobianRange J = mfem_oracle::jacobian_range(mesh, level == 0 ? 7 : 0);
      ok = ok && J.min_det > 0;
      std::printf("%s{\"level\": %d, \"elements\": %d, \"points\": %ld, \"min_det_J\": %.6e, \"min_scaled_J\": %.6f",
                  level ? ", " : "", level, J.elements, J.points, J.min_det, J.min_scaled);
      if (poisson) {
        const mfem_oracle::PoissonResult P = mfem_oracle::solve_poisson(mesh);
        ok = ok && P.converged;
        std::printf(", \"poisson\": {\"dofs\": %d, \"iterations\": %d, \"converged\": %s, \"l2_error\": %.6e, "
                    "\"l2_relative\": %.6e}",
                    P.dofs, P.iterations, P.converged ? "true" : "false", P.l2_error, P.l2_relative);
      }
      std::printf("}");
      std::fflush(stdout);
    }
    std::printf("], \"ok\": %s}\n", ok ? "true" : "false");
    return ok ? 0 : 3;
  } catch (const std::exception& e) {
    std::cerr << "ballmap_mfem_check: " << e.what() << "\n";
    return 2;
  }
}
