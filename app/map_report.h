// SPDX-License-Identifier: GPL-3.0-or-later
// The JSON report of `ballmap map`: input counts, each stage's statistics and timings,
// and the distortion of the harmonic and the final map (§5.4).
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "ballmap/core/distortion.h"
#include "ballmap/flipfix/flip_repair.h"
#include "ballmap/param/volume_param.h"

namespace ballmap::app {

nlohmann::json stats_to_json(const DistributionStats& s);

// The report of issue #3: input, sphere_map, harmonic_map, omt, map.
nlohmann::json map_report(const BallMapResult& r, const MapDistortion& harmonic, const MapDistortion& final_map);

// The "flipfix" object: counts before/after, clusters, rings, vertices, time, distortion of
// the repaired regions before and after.
nlohmann::json flipfix_to_json(const FlipRepairReport& f);

// Writes a report (map, fit, iga-check) as indented JSON, atomically, and says so on stderr.
void write_report(const std::string& path, const nlohmann::json& report);

}  // namespace ballmap::app
