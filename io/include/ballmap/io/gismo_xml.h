// SPDX-License-Identifier: GPL-3.0-or-later
// G+Smo XML for fit/'s multipatch B-spline volumes: TensorBSpline3 geometries (three KnotVectors,
// coefs u fastest) and a MultiPatch block with its interfaces and boundary; read with io's scanner.
#pragma once

#include <string>

#include "ballmap/core/multipatch.h"

namespace ballmap {

// Writes mp as G+Smo XML: patch i is <Geometry type="TensorBSpline3" id="i">, the MultiPatch has
// id = #patches, <patches type="id_range">0 #patches-1</patches>, one interface per line as
// "patch side patch side dirMap[3] dirOrientation[3]" (G+Smo's reading order) and the boundary
// as "patch side" pairs. Numbers are written with %.17g, so they read back bit for bit.
// Throws std::runtime_error if the file cannot be written.
void write_gismo_xml(const std::string& path, const Multipatch& mp);

// Reads the subset write_gismo_xml writes (geometry ids and id_range / id_index patch lists as
// G+Smo allows): the patches in the order of the MultiPatch's list, interfaces and boundary
// mapped to those positions. Throws InputError(path, fault) if the file cannot be opened, on
// malformed XML (with its line), a missing or unexpected element or attribute, a non-number or
// markup inside a number list, an invalid knot vector, a wrong number of coefficients, or an
// interface or boundary entry naming an unknown patch or side.
Multipatch read_gismo_xml(const std::string& path);

}  // namespace ballmap
