// SPDX-License-Identifier: GPL-3.0-or-later
// A convex polyhedron as vertex loops of its faces, cut down from a cube by half-spaces; each
// vertex remembers three planes through it so that it can be recomputed as their intersection.
#pragma once

#include <array>
#include <span>
#include <vector>

#include <Eigen/Core>

namespace ballmap::detail {

// The plane u·x = d (|u| = 1), bounding the half-space u·x <= d.
struct Plane {
  Eigen::Vector3d u;
  double d;
};

// An orthonormal pair with e1 × e2 = u, for unit u.
void plane_frame(const Eigen::Vector3d& u, Eigen::Vector3d& e1, Eigen::Vector3d& e2);

class ConvexPolyhedron {
 public:
  // A face on planes()[plane]: loop()[begin, begin + size) are its vertices, counter-clockwise
  // seen from outside.
  struct Face {
    int plane;
    int begin;
    int size;
  };

  // The cube |x_k| <= s. planes[first + 0..5] must be the planes x <= s, -x <= s, y <= s,
  // -y <= s, z <= s, -z <= s; `planes` must outlive the polyhedron's use.
  void set_cube(std::span<const Plane> planes, int first, double s);

  // Keeps the part in the half-space of planes[k]. Vertices within a relative 1e-13 of the plane
  // count as on it, so a second copy of a face's plane leaves the polyhedron unchanged. Returns
  // false if nothing is left.
  bool cut(int k);

  std::span<const Face> faces() const { return faces_; }
  std::span<const int> loop() const { return loop_; }
  const Eigen::Vector3d& position(int v) const { return vertex_[v].x; }
  // A plane other than `f` through both vertices a and b (so containing the edge ab), or -1.
  int edge_plane(int a, int b, int f) const;
  // Whether every vertex is strictly inside the unit ball (then so is the polyhedron).
  bool inside_unit_ball() const;

 private:
  struct Vertex {
    Eigen::Vector3d x;
    double scale;               // |x|_1, for the on-plane tolerance
    std::array<int, 3> planes;  // three planes through x
  };
  struct Crossing {
    int a, b, v;  // the new vertex v on edge (a, b), a < b
  };

  int crossing_vertex(int a, int b, int k);
  void add_to_cap(int v);
  void append_cap(int k);

  std::span<const Plane> planes_;
  std::vector<Vertex> vertex_;
  std::vector<int> live_;       // the vertices of the current faces
  std::vector<double> side_;    // per vertex: signed distance from the cutting plane (0: on it)
  std::vector<char> in_cap_;    // per vertex: already collected for the cap face
  std::vector<Face> faces_, new_faces_;
  std::vector<int> loop_;       // the faces' loops (an arena; cut appends, set_cube clears)
  std::vector<int> new_live_, cap_;
  std::vector<Crossing> crossings_;
  std::vector<Eigen::Vector2d> cap_point_;
  std::vector<std::pair<double, int>> cap_order_;
};

}  // namespace ballmap::detail
