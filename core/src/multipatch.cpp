// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/core/multipatch.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>

namespace ballmap {

std::string side_name(Side s) {
  static const char* names[] = {"west (u=0)", "east (u=1)", "south (v=0)", "north (v=1)", "front (w=0)", "back (w=1)"};
  return names[static_cast<int>(s) - 1];
}

namespace {

std::array<int, 2> tangential(Side s) {
  const int d = side_direction(s);
  return {d == 0 ? 1 : 0, d == 2 ? 1 : 2};
}

// One of the eight maps of a side's net onto another's: the first's tangential direction t
// goes to the second's tangential direction (swap ? 1 - t : t), reversed if flip[t].
struct SquareMap {
  bool swap;
  std::array<bool, 2> flip;
};

std::string describe(const PatchSide& s) { return "patch " + std::to_string(s.patch) + " side " + side_name(s.side); }

bool same_point(const Eigen::Vector3d& x, const Eigen::Vector3d& y, double tol) {
  return tol == 0 ? x == y : (x - y).norm() <= tol;
}

// Knot vectors of B (direction db) equal to A's (direction da), reversed if flip.
bool same_knots(const BSplineBasis& A, const BSplineBasis& B, bool flip) {
  if (A.degree() != B.degree() || A.knots().size() != B.knots().size()) return false;
  const auto& a = A.knots();
  const auto& b = B.knots();
  for (size_t i = 0; i < a.size(); ++i) {
    // Compare in normalized parameters, so an interface between patches on different domains counts.
    const double ta = (a[i] - A.lo()) / (A.hi() - A.lo());
    const double tb = flip ? (B.hi() - b[b.size() - 1 - i]) / (B.hi() - B.lo()) : (b[i] - B.lo()) / (B.hi() - B.lo());
    if (std::abs(ta - tb) > 1e-12) return false;
  }
  return true;
}

class SideMatcher {
 public:
  SideMatcher(const std::vector<TensorVolume>& patches, double tol) : patches_(patches), tol_(tol) {}

  // Position in B's side net of position (a, b) of A's side net under m.
  std::array<int, 2> image(const PatchSide& A, const SquareMap& m, int a, int b) const {
    const auto tA = tangential(A.side);
    const std::array<int, 2> nA{patches_[A.patch].count(tA[0]), patches_[A.patch].count(tA[1])};
    std::array<int, 2> q{m.flip[0] ? nA[0] - 1 - a : a, m.flip[1] ? nA[1] - 1 - b : b};
    if (m.swap) std::swap(q[0], q[1]);
    return q;
  }

  bool sizes_fit(const PatchSide& A, const PatchSide& B, const SquareMap& m) const {
    const auto tA = tangential(A.side), tB = tangential(B.side);
    const TensorVolume &PA = patches_[A.patch], &PB = patches_[B.patch];
    for (int t = 0; t < 2; ++t)
      if (PA.count(tA[t]) != PB.count(tB[m.swap ? 1 - t : t])) return false;
    return true;
  }

  bool point_matches(const PatchSide& A, const PatchSide& B, const SquareMap& m, int a, int b) const {
    const auto q = image(A, m, a, b);
    const Eigen::Vector3d x = patches_[A.patch].control.row(side_control_index(patches_[A.patch], A.side, a, b));
    const Eigen::Vector3d y = patches_[B.patch].control.row(side_control_index(patches_[B.patch], B.side, q[0], q[1]));
    return same_point(x, y, tol_);
  }

  // The four corners coincide under m (whatever the sizes of the two nets).
  bool corners_match(const PatchSide& A, const PatchSide& B, const SquareMap& m) const {
    const auto tA = tangential(A.side), tB = tangential(B.side);
    const TensorVolume &PA = patches_[A.patch], &PB = patches_[B.patch];
    for (int ca = 0; ca < 2; ++ca)
      for (int cb = 0; cb < 2; ++cb) {
        std::array<int, 2> q{m.flip[0] ? 1 - ca : ca, m.flip[1] ? 1 - cb : cb};
        if (m.swap) std::swap(q[0], q[1]);
        const Eigen::Vector3d x =
            PA.control.row(side_control_index(PA, A.side, ca * (PA.count(tA[0]) - 1), cb * (PA.count(tA[1]) - 1)));
        const Eigen::Vector3d y =
            PB.control.row(side_control_index(PB, B.side, q[0] * (PB.count(tB[0]) - 1), q[1] * (PB.count(tB[1]) - 1)));
        if (!same_point(x, y, tol_)) return false;
      }
    return true;
  }

  bool nets_match(const PatchSide& A, const PatchSide& B, const SquareMap& m) const {
    if (!sizes_fit(A, B, m)) return false;
    const auto tA = tangential(A.side), tB = tangential(B.side);
    const TensorVolume &PA = patches_[A.patch], &PB = patches_[B.patch];
    for (int t = 0; t < 2; ++t)
      if (!same_knots(PA.bases[tA[t]], PB.bases[tB[m.swap ? 1 - t : t]], m.flip[t])) return false;
    for (int b = 0; b < PA.count(tA[1]); ++b)
      for (int a = 0; a < PA.count(tA[0]); ++a)
        if (!point_matches(A, B, m, a, b)) return false;
    return true;
  }

 private:
  const std::vector<TensorVolume>& patches_;
  double tol_;
};

Interface make_interface(const PatchSide& A, const PatchSide& B, const SquareMap& m) {
  Interface f{A, B, {}, {}};
  const auto tA = tangential(A.side), tB = tangential(B.side);
  const int nA = side_direction(A.side), nB = side_direction(B.side);
  f.direction_map[nA] = nB;
  f.same_orientation[nA] = side_at_end(A.side) == side_at_end(B.side);
  for (int t = 0; t < 2; ++t) {
    f.direction_map[tA[t]] = tB[m.swap ? 1 - t : t];
    f.same_orientation[tA[t]] = !m.flip[t];
  }
  return f;
}

}  // namespace

int side_control_index(const TensorVolume& patch, Side side, int a, int b) {
  const int d = side_direction(side);
  const auto t = tangential(side);
  std::array<int, 3> ijk;
  ijk[d] = side_at_end(side) ? patch.count(d) - 1 : 0;
  ijk[t[0]] = a;
  ijk[t[1]] = b;
  return patch.index(ijk[0], ijk[1], ijk[2]);
}

Multipatch build_multipatch(std::vector<TensorVolume> patches, double tol) {
  Multipatch mp{std::move(patches), {}, {}};
  const SideMatcher matcher(mp.patches, tol);
  std::vector<PatchSide> sides;
  for (int p = 0; p < static_cast<int>(mp.patches.size()); ++p)
    for (int s = 1; s <= 6; ++s) sides.push_back({p, static_cast<Side>(s)});
  std::vector<std::optional<PatchSide>> partner(sides.size());
  for (size_t i = 0; i < sides.size(); ++i)
    for (size_t j = i + 1; j < sides.size(); ++j) {
      const PatchSide &A = sides[i], &B = sides[j];
      bool touching = false;
      std::optional<SquareMap> match;
      for (int code = 0; code < 8 && !match; ++code) {
        const SquareMap m{(code & 4) != 0, {(code & 1) != 0, (code & 2) != 0}};
        if (!matcher.corners_match(A, B, m)) continue;
        touching = true;
        if (matcher.nets_match(A, B, m)) match = m;
      }
      if (!touching) continue;
      if (!match)
        throw std::invalid_argument("multipatch: " + describe(A) + " and " + describe(B) +
                                    " share their corners but not their knots and control points (non-conforming interface)");
      for (size_t k : {i, j})
        if (partner[k])
          throw std::invalid_argument("multipatch: " + describe(sides[k]) + " matches both " + describe(*partner[k]) + " and " +
                                      describe(sides[k == i ? j : i]));
      partner[i] = B;
      partner[j] = A;
      mp.interfaces.push_back(make_interface(A, B, *match));
    }
  for (size_t i = 0; i < sides.size(); ++i)
    if (!partner[i]) mp.boundary.push_back(sides[i]);
  return mp;
}

int element_count(const Multipatch& mp) {
  int n = 0;
  for (const TensorVolume& V : mp.patches) {
    int m = 1;
    for (int d = 0; d < 3; ++d) m *= static_cast<int>(V.bases[d].breakpoints().size()) - 1;
    n += m;
  }
  return n;
}

}  // namespace ballmap
