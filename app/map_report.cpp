// SPDX-License-Identifier: GPL-3.0-or-later
#include "map_report.h"

#include <iostream>

#include "ballmap/io/atomic_write.h"

namespace ballmap::app {

nlohmann::json stats_to_json(const DistributionStats& s) {
  return {{"mean", s.mean}, {"std", s.std}, {"p5", s.p5}, {"p50", s.p50}, {"p95", s.p95},
          {"min", s.min},   {"max", s.max}, {"count", s.count}};
}

nlohmann::json map_report(const BallMapResult& r, const MapDistortion& harmonic, const MapDistortion& final_map) {
  nlohmann::json history = nlohmann::json::array();
  for (const OmtIteration& it : r.omt.history)
    history.push_back({{"iteration", it.iteration},
                       {"max_rel_cell_error", it.max_rel_error},
                       {"rms_rel_cell_error", it.rms_rel_error},
                       {"step", it.step},
                       {"empty_cells", it.empty_cells},
                       {"seconds", it.seconds}});
  return {
      {"input",
       {{"vertices", r.source.num_vertices()},
        {"tets", r.source.num_tets()},
        {"boundary_vertices", r.boundary_vertices.size()}}},
      {"sphere_map",
       {{"method", r.sphere.method},
        {"iterations", r.sphere.iterations},
        {"harmonic_energy", r.sphere.harmonic_energy},
        {"folded_triangles", r.sphere.folded_triangles},
        {"seconds", r.sphere.seconds}}},
      {"harmonic_map",
       {{"inverted_tets", r.harmonic.inverted_tets},
        {"seconds", r.harmonic.seconds},
        {"volume_distortion", stats_to_json(harmonic.volume)},
        {"angle_distortion", stats_to_json(harmonic.angle)}}},
      {"omt",
       {{"converged", r.omt.converged},
        {"newton_iterations", r.omt.iterations},
        {"max_rel_cell_error", r.omt.max_rel_error},
        {"rms_rel_cell_error", r.omt.rms_rel_error},
        {"empty_cells", r.omt.empty_cells},
        {"seconds", r.omt.seconds},
        {"history", history}}},
      {"map",
       {{"inverted_tets", final_map.inverted_tets},
        {"boundary_cells_off_sphere", r.boundary_off_sphere_cells},
        {"volume_distortion", stats_to_json(final_map.volume)},
        {"angle_distortion", stats_to_json(final_map.angle)},
        {"seconds", r.map_seconds},
        {"total_seconds", r.seconds}}},
  };
}

nlohmann::json flipfix_to_json(const FlipRepairReport& f) {
  return {{"inverted_tets_before", f.inverted_before},
          {"inverted_tets_after", f.inverted_after},
          {"folded_triangles_before", f.folded_before},
          {"folded_triangles_after", f.folded_after},
          {"bad_tets_before", f.bad_before},
          {"bad_tets_after", f.bad_after},
          {"outside_ball_after", f.outside_ball_after},
          {"clusters", f.clusters},
          {"regions_solved", f.regions_solved},
          {"unresolved_clusters", f.unresolved_clusters},
          {"max_rings_used", f.max_rings_used},
          {"free_vertices", f.free_vertices},
          {"vertices_moved", f.vertices_moved},
          {"work", f.work},
          {"seconds", f.seconds},
          {"volume_distortion_before", stats_to_json(f.volume_before)},
          {"volume_distortion_after", stats_to_json(f.volume_after)}};
}

void write_report(const std::string& path, const nlohmann::json& report) {
  write_atomically(path, [&](std::ostream& out) { out << report.dump(2) << "\n"; });
  std::cerr << "wrote " << path << "\n";
}

}  // namespace ballmap::app
