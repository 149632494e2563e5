// SPDX-License-Identifier: GPL-3.0-or-later
// MFEM NURBS mesh v1.0 in the `patches` variant for fit/'s multipatch B-spline volumes: patch
// topology (hexes, boundary quads, edges with knot-vector indices) and per-patch control points.
#pragma once

#include <string>

#include "ballmap/core/multipatch.h"

namespace ballmap {

// Writes mp as "MFEM NURBS mesh v1.0": `dimension 3`; `elements`, one hexahedron per patch
// ("p+1 5 v0..v7", attribute p+1, corners in MFEM's order (u,v,w) = 000 100 110 010 001 101 111
// 011); `boundary`, one quad "b+1 3 ..." per entry b of mp.boundary (MFEM's outward hex face of that
// side, starting at its lowest vertex); `edges`, each shared patch edge once as "kv a b" with the
// knot vector running from vertex a to b, parallel edges of a patch in one class kv; `vertices`;
// then `patches`, each with its three knot vectors ("degree ncp knots"), `dimension 3` and
// `controlpoints_cartesian` "x y z 1" (u fastest). Vertices are the patch corners glued through
// mp.interfaces, numbered so that every edge row has a < b: MFEM's reader takes the direction of a
// knot vector on a patch from the vertex numbers (see read_mfem_nurbs), and only then reads the
// spline written. Numbers are written with %.17g. Throws std::invalid_argument if the edges cannot
// be oriented consistently, an edge class joins knot vectors that differ (up to reversal), or no
// numbering has every row ascending; std::runtime_error if the file cannot be written (no partial
// file is left).
void write_mfem_nurbs(const std::string& path, const Multipatch& mp);

// Reads the subset write_mfem_nurbs writes: `controlpoints`, `controlpoints_homogeneous` or
// `controlpoints_cartesian` with weight 1, '#' comments anywhere. The interfaces are the pairs
// of patch sides with the same four vertices (direction map and orientation from the corners),
// the boundary the other sides. Throws InputError(path, fault) if the file cannot be opened, on
// a wrong header or section name, a non-number, a dimension other than 3, an element that is not
// a hexahedron, a vertex index out of range, an invalid knot vector, a weight other than 1, an
// edges section that misses a patch edge or gives parallel edges of a patch different knot
// vectors, a boundary section that does not list exactly the sides in no interface, or a patch
// that MFEM would evaluate with other knots than its own: MFEM gives each patch its class's knot
// vector, from the first patch of the class, flipped when the two patches' edges from corner 0
// along that direction differ in whether they run to a higher vertex number (mesh/nurbs.cpp,
// NURBSExtension::Load, CheckKVDirection, CreateComprehensiveKV), whatever the `edges` rows say.
Multipatch read_mfem_nurbs(const std::string& path);

}  // namespace ballmap
