// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/core/orientation.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

namespace ballmap {

int orient3d(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
             const Eigen::Vector3d& d) {
  using P = CGAL::Epick::Point_3;
  // CGAL::orientation(p, q, r, s) is POSITIVE when s lies on the positive side of (p, q, r),
  // i.e. det[q-p, r-p, s-p] > 0: the same sign as our signed volume.
  const CGAL::Orientation o = CGAL::orientation(P(a.x(), a.y(), a.z()), P(b.x(), b.y(), b.z()),
                                                P(c.x(), c.y(), c.z()), P(d.x(), d.y(), d.z()));
  return o == CGAL::POSITIVE ? 1 : (o == CGAL::NEGATIVE ? -1 : 0);
}

std::vector<int> inverted_tets(const RowMatrixX4i& T, const RowMatrixX3d& X) {
  std::vector<int> inverted;
  for (int t = 0; t < T.rows(); ++t)
    if (orient3d(X.row(T(t, 0)), X.row(T(t, 1)), X.row(T(t, 2)), X.row(T(t, 3))) <= 0) inverted.push_back(t);
  return inverted;
}

std::vector<int> folded_faces(const RowMatrixX3i& F, const RowMatrixX3d& X) {
  std::vector<int> folded;
  for (int f = 0; f < F.rows(); ++f)
    if (orient3d(Eigen::Vector3d::Zero(), X.row(F(f, 0)), X.row(F(f, 1)), X.row(F(f, 2))) <= 0) folded.push_back(f);
  return folded;
}

}  // namespace ballmap
