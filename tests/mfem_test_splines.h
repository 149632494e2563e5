// SPDX-License-Identifier: GPL-3.0-or-later
// Splines and files for the MFEM NURBS export tests (tests/test_io_spline_export.cpp and MFEM
// itself in tests/mfem): knot lines that are not symmetric on any axis, patches reparametrized
// against the knot vectors they share, and files renumbered so that MFEM reads another spline.
#pragma once

#include <algorithm>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "ballmap/fit/cubed_sphere.h"

namespace ballmap::testing_splines {

// Seven-patch knot lines, none symmetric; dyadic, so that 1 - t is exact.
inline CubedSphereKnots skewed_knots() {
  CubedSphereKnots k;
  k.axes = {{{0, 0.125, 0.5625, 1}, {0, 0.3125, 0.4375, 1}, {0, 0.5, 0.8125, 1}}};
  k.radial = {0, 0.1875, 0.4375, 1};
  return k;
}

// The same volume with directions d0 != d1 reversed (t -> lo + hi - t; det J keeps its sign).
inline TensorVolume reversed(const TensorVolume& V, int d0, int d1) {
  std::array<BSplineBasis, 3> bases = V.bases;
  for (int d : {d0, d1}) {
    std::vector<double> t = V.bases[d].knots();
    std::reverse(t.begin(), t.end());
    for (double& x : t) x = V.bases[d].lo() + V.bases[d].hi() - x;
    bases[d] = BSplineBasis(V.bases[d].degree(), t);
  }
  Eigen::Matrix<double, Eigen::Dynamic, 3> P(V.control.rows(), 3);
  for (int k = 0; k < V.count(2); ++k)
    for (int j = 0; j < V.count(1); ++j)
      for (int i = 0; i < V.count(0); ++i) {
        std::array<int, 3> src{i, j, k};
        for (int d : {d0, d1}) src[d] = V.count(d) - 1 - src[d];
        P.row(V.index(i, j, k)) = V.control.row(V.index(src[0], src[1], src[2]));
      }
  return TensorVolume(bases, P);
}

// cubed_sphere_ball(degree, skewed_knots()) with shell 1 reversed along u and v and shell 4 along v
// and w (radially): knot-vector classes whose patches run both ways.
inline Multipatch seven_skewed_reversed(int degree) {
  std::vector<TensorVolume> patches = cubed_sphere_ball(degree, skewed_knots()).patches;
  patches[1] = reversed(patches[1], 0, 1);
  patches[4] = reversed(patches[4], 1, 2);
  return build_multipatch(patches);
}

// The MFEM NURBS file `text` with vertex numbers a and b exchanged in its `elements`, `boundary`
// and `edges` sections: the same patches, topology and knot-vector directions under another
// numbering.

inline std::string swap_vertex_labels(const std::string& text, int a, int b) {
  std::istringstream in(text);
  std::ostringstream out;
  std::string line, section;
  while (std::getline(in, line)) {
    std::istringstream words(line);
    std::vector<std::string> w{std::istream_iterator<std::string>(words), std::istream_iterator<std::string>()};
    if (w.empty()) {
      section.clear();
    } else if (w.size() == 1) {
      if (w[0] == "elements" || w[0] == "boundary" || w[0] == "edges") section = w[0];
    } else if (!section.empty()) {
      line.clear();
      for (size_t i = 0; i < w.size(); ++i) {
        if (i >= (section == "edges" ? 1u : 2u)) {
          const int v = std::stoi(w[i]);
          w[i] = std::to_string(v == a ? b : v == b ? a : v);
        }
        line += (i ? " " : "") + w[i];
      }
    }
    out << line << "\n";
  }
  return out.str();
}

}  // namespace ballmap::testing_splines
