// SPDX-License-Identifier: GPL-3.0-or-later
// Which sites of a power diagram share a facet, read off CGAL's 3-D regular triangulation
// (internal to param/; this header keeps CGAL's heavy headers out of the files that use it).
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "ballmap/core/tet_mesh.h"

namespace ballmap::detail {

// The power diagram's adjacency in compressed rows: the neighbours of site u (the finite vertices
// joined to u by an edge of the regular triangulation) are neighbours[offset[u] .. offset[u + 1]),
// in increasing order. A hidden site (not a vertex of the triangulation: its power cell is empty)
// has none and hidden[u] = 1.
struct PowerAdjacency {
  std::vector<int> offset;      // #P + 1
  std::vector<int> neighbours;  // twice the number of finite edges
  std::vector<char> hidden;     // #P
  int hidden_count = 0;
};

// The regular triangulation of weighted points (P_u, weights_u), power distance
// |x - P_u|² - weights_u (Epick: exact predicates), kept between calls for the same points.
class PowerDiagram {
 public:
  PowerDiagram();
  PowerDiagram(PowerDiagram&&) noexcept;
  PowerDiagram& operator=(PowerDiagram&&) noexcept;
  ~PowerDiagram();

  // The diagram of new weights (#P) for the points P (#P by 3, distinct, the same points as in the
  // previous call if any). The previous triangulation is kept when it is still the regular one:
  // all points are its vertices and every interior facet is strictly locally regular for the new
  // weights (which characterizes the regular triangulation; a tie rebuilds). Otherwise it is
  // rebuilt at once, in CGAL's spatial order of the points (sorted once for them). Either way the adjacency is the same. With
  // stop_at_hidden, a rebuild stops at the first hidden site and returns false, leaving no
  // diagram (the next call rebuilds); otherwise it returns true.
  bool compute(const RowMatrixX3d& P, const Eigen::VectorXd& weights, bool stop_at_hidden = false);

  const PowerAdjacency& adjacency() const { return adjacency_; }
  bool reused() const { return reused_; }  // whether the last compute kept the triangulation

 private:
  struct Triangulation;
  std::unique_ptr<Triangulation> triangulation_;
  PowerAdjacency adjacency_;
  bool reused_ = false;
  RowMatrixX3d sorted_points_;  // the points that order_ sorts
  std::vector<std::size_t> order_;
};

}  // namespace ballmap::detail
