// SPDX-License-Identifier: GPL-3.0-or-later
// A convex polyhedron cut down from a cube by half-spaces, kept as its vertices: each is the meeting
// point of three planes, listed counter-clockwise seen from outside (the dual triangulation).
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

// The vertices and their plane triples form a triangulated sphere (Ray, Sokolov, Lefebvre, Lévy,
// "Meshless Voronoi on the GPU", ACM TOG 37(6), 2018): a cut removes the vertices outside the new
// plane (or on it) and joins the boundary of the hole to it; the faces are the fans of the planes.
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
  // false if nothing with an interior is left.
  bool cut(int k);

  // The faces of the current polyhedron (built on the first call after a cut).
  std::span<const Face> faces();
  std::span<const int> loop() const { return loop_; }  // the faces' vertices, after faces()
  const Eigen::Vector3d& position(int v) const { return vertex_[v].x; }
  // A plane other than `f` through both vertices a and b (so containing the edge ab), or -1.
  int edge_plane(int a, int b, int f) const;
  // Whether every vertex is strictly inside the unit ball (then so is the polyhedron).
  bool inside_unit_ball() const;

 private:
  struct Vertex {
    Eigen::Vector3d x;
    double scale;               // |x|_1, for the on-plane tolerance
    std::array<int, 3> planes;  // the planes through x, counter-clockwise seen from outside
  };
  // A directed dual edge a → b of vertex v: a vertex with planes (a, b, c) has a → b, b → c and
  // c → a, and the vertex at the other end of its polyhedron edge on planes a and b has b → a.
  struct Edge {
    int a, b, v;
  };
  // Around face p, the vertex with planes (p, x, y) (rotated to start at p) is followed by the one
  // with (p, y, z).
  struct FanEntry {
    int x, y, v;
  };

  Eigen::Vector3d crossing(const Edge& e, int k) const;

  std::span<const Plane> planes_;
  std::vector<Vertex> vertex_, next_vertex_;
  std::vector<double> side_;  // per vertex: signed distance from the cutting plane (0: on it)
  std::vector<Edge> hole_;
  bool faces_built_ = false;
  std::vector<Face> faces_;
  std::vector<int> loop_;
  std::vector<int> fan_start_, fill_;
  std::vector<FanEntry> fan_;
  std::vector<char> used_;
};

}  // namespace ballmap::detail
