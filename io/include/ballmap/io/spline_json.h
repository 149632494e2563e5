// SPDX-License-Identifier: GPL-3.0-or-later
// JSON for scripts: fit/'s multipatch B-spline volume with degrees, knot vectors, control points
// (u fastest), interfaces and boundary sides (G+Smo side numbers), written and read back exactly.
#pragma once

#include <string>

#include "ballmap/core/multipatch.h"

namespace ballmap {

// Writes {"format": "ballmap-multipatch", "version": 1, "patches": [{"degrees": [3],
// "knots": [[u...], [v...], [w...]], "control_points": [[x, y, z], ...]}], "interfaces":
// [{"first": {"patch", "side"}, "second": {...}, "direction_map": [3], "same_orientation": [3]}],
// "boundary": [{"patch", "side"}]} with sides 1..6 (west east south north front back). Numbers
// round-trip exactly. Throws std::runtime_error if the file cannot be written (no partial file).
void write_spline_json(const std::string& path, const Multipatch& mp);

// Reads what write_spline_json writes. Throws InputError(path, fault) if the file cannot be
// opened, is not JSON, has another format or version, a missing or mistyped member, an invalid
// knot vector, a wrong number of control points, or an interface or boundary entry naming an
// unknown patch or side or a direction map that is no permutation.
Multipatch read_spline_json(const std::string& path);

}  // namespace ballmap
