// SPDX-License-Identifier: GPL-3.0-or-later
#include "summary_json.h"

#include <cstdio>

namespace ballmap::app {

nlohmann::json summary_to_json(const MeshSummary& s) {
  auto vec = [](const Eigen::Vector3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); };
  return {{"vertices", s.vertices},
          {"tets", s.tets},
          {"boundary_vertices", s.boundary_vertices},
          {"boundary_triangles", s.boundary_triangles},
          {"volume", s.volume},
          {"min_tet_volume", s.min_tet_volume},
          {"max_tet_volume", s.max_tet_volume},
          {"bbox_min", vec(s.bbox_min)},
          {"bbox_max", vec(s.bbox_max)},
          {"min_dihedral_deg", s.min_dihedral_deg},
          {"max_dihedral_deg", s.max_dihedral_deg}};
}

std::string summary_to_text(const MeshSummary& s) {
  char buf[1024];
  std::snprintf(buf, sizeof buf,
                "vertices            %d\n"
                "tets                %d\n"
                "boundary vertices   %d\n"
                "boundary triangles  %d\n"
                "volume              %.10g\n"
                "bounding box        [%.6g, %.6g] x [%.6g, %.6g] x [%.6g, %.6g]\n"
                "dihedral angles     %.2f .. %.2f degrees\n",
                s.vertices, s.tets, s.boundary_vertices, s.boundary_triangles, s.volume, s.bbox_min.x(),
                s.bbox_max.x(), s.bbox_min.y(), s.bbox_max.y(), s.bbox_min.z(), s.bbox_max.z(), s.min_dihedral_deg,
                s.max_dihedral_deg);
  return buf;
}

}  // namespace ballmap::app
