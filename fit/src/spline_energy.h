// SPDX-License-Identifier: GPL-3.0-or-later
// The energy the spline passes share (untangle_spline, improve_spline, fit_boundary_to_surface;
// internal to fit/): Garanzha et al.'s foldover-free energy of a fit over its Gauss points and an
// active set of check points by sum factorization, with its setup and active-set helpers.
#pragma once

#include <array>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "ballmap/fit/jacobian_certificate.h"
#include "ballmap/core/multipatch.h"
#include "ballmap/fit/multipatch_dofs.h"

namespace ballmap::detail {

constexpr double kBarrierEps = 0;  // E_0 is +∞ (a failed evaluation) unless every D > 0
constexpr int kMaxOuterIterations = 100;

constexpr int kPolishSolves = 3;  // solves after the first state with det J > 0 at every check point
constexpr double kEnergyTolerance = 1e-3;

// A check point enters the energy where D <= kActiveBelow: folded, or close enough to fold when
// its neighbours are pushed.
constexpr double kActiveBelow = 0.05;

// Nodes of one direction of a patch (ascending) and the basis functions nonzero there.
struct DirectionTable {
  std::vector<double> node, weight;  // nodes; weight: the Gauss weights (empty for the det J nodes)
  std::vector<int> first;            // nodes: index of the first nonzero function (span - p)
  std::vector<int> element;          // nodes: index of the element (knot span of nonzero length) holding the node
  std::vector<double> length;        // nodes: the length of that element
  Eigen::MatrixXd value, slope;      // p+1 by nodes: N and N' of functions first .. first + p
};

DirectionTable direction_table(const BSplineBasis& basis, std::vector<double> node, std::vector<double> weight);

// The n Gauss nodes of every element of one direction, ascending, with their weights.
DirectionTable gauss_table(const BSplineBasis& basis, int n);

// det J at every node triple (i fastest) of the tables' nodes t of the volume with V's bases and
// control points C (TensorVolume::for_each_grid_jacobian).
std::vector<double> grid_dets(const TensorVolume& V, const Eigen::MatrixX3d& C, const std::array<DirectionTable, 3>& t);

// The gradients ∇N = (N'_a N_b N_c, N_a N'_b N_c, N_a N_b N'_c) of the (p+1)³ functions nonzero at
// node (i, j, k) of the tables t, a fastest, with their control indices in V:
// J = Σ P_abc ∇N_abcᵀ there.
void node_gradients(const TensorVolume& V, const std::array<DirectionTable, 3>& t, int i, int j, int k,
                    std::vector<Eigen::Vector3d>& gradient, std::vector<int>& control);

// A tensor grid of points of one patch where det J is checked (spline_quality's Gauss points or
// its det J interpolation nodes) and which of them are in the energy.
struct CheckGrid {
  std::array<DirectionTable, 3> dirs;
  std::vector<double> ball_det;  // points (u fastest): det J_ball
  std::vector<char> is_active;   // points: in the energy
  bool may_activate = true;      // false for Gauss points the energy already has
};

// A check point in the energy: its grid (0: Gauss, 1: det J nodes) and index there (u fastest), its
// J_ball⁻¹ c and its weight, and the gradients of the functions nonzero there with their control
// indices (node_gradients).
struct ActivePoint {
  int grid = 0, point = 0;
  Eigen::Matrix3d normalize;
  double weight = 0;
  std::vector<Eigen::Vector3d> gradient;
  std::vector<int> control;
};

// One patch's Gauss points of the energy, u fastest (for_each_gauss_point order), its check
// grids with the points of them in the energy, and its unknowns.
struct PatchPoints {
  std::array<DirectionTable, 3> dirs;
  std::vector<Eigen::Matrix3d> normalize;  // points: J_ball⁻¹ c, so J = J_fit · normalize
  std::vector<double> weight;              // points: w_g det J_ball
  std::array<CheckGrid, 2> checks;         // spline_quality's Gauss points, its det J nodes
  std::vector<ActivePoint> active;         // the check points in the energy
  std::vector<int> free;                   // control index -> unknown (free dof) or -1 (fixed)
  std::array<int, 3> elements{};           // elements per direction
  std::vector<char> in_energy;             // elements (u fastest): some free function is nonzero there
};

// The element of patch P (u fastest) holding point q of check grid G.
int element_of(const PatchPoints& P, const CheckGrid& G, int q);

// A point of the fit's boundary tied to the input surface: x(ξ) = Σ value_i P_control_i, pulled
// towards target (its closest surface point) along normal, and weakly in all directions.
struct SurfaceSample {
  std::vector<int> control;  // control rows of the patch
  std::vector<double> value;
  Eigen::Vector3d target = Eigen::Vector3d::Zero(), normal = Eigen::Vector3d::Zero();
  double weight = 0;
};

// The sample of T's point at uvw: the control rows of the functions nonzero there with their
// values (target, normal and weight left to the caller).
SurfaceSample surface_sample(const TensorVolume& T, const Eigen::Vector3d& uvw);

// A floor on the scaled Jacobian s = det J / (|c₁| |c₂| |c₃|) (c_i the columns of the parametric
// Jacobian J): w (floor / s - 1)² where 0 < s < floor, else 0 (where det J <= 0 the barrier of
// E_0 is +∞ already); with dJ non-null adds its derivative in J to *dJ. C¹ at the floor, +∞ as s → 0.
double scaled_floor_term(const Eigen::Matrix3d& J, double floor, double w, Eigen::Matrix3d* dJ);

// E_ε of untangle_spline over the unknowns x (3 per free dof); the fixed control points are read
// from the patches.
class SplineEnergy {
 public:
  // anchor: 3 per unknown, the position a free boundary control point is tied to with weight
  // anchor_weight (NaN for the interior ones).
  SplineEnergy(const Multipatch& fit, const std::vector<PatchPoints>& points, int unknowns, int n,
               const std::vector<double>& anchor, double anchor_weight)
      : fit_(fit), points_(points), unknowns_(unknowns), n_(n), anchor_(anchor), anchor_weight_(anchor_weight) {}

  int num_parameters() const { return 3 * unknowns_; }
  // Adds Σ_s w_s ((n_s·r_s)² + kPointToPoint |r_s|²), r_s = x(ξ_s) - target_s, over the samples of
  // every patch (surface[p]: patch p's; null: none).
  void set_surface(const std::vector<std::vector<SurfaceSample>>* surface) { surface_ = surface; }
  // Adds scaled_floor_term(J_fit, floor, w) at every point of the energy (0: none).
  void set_scaled_floor(double floor) { scaled_floor_ = floor; }
  // The points at which J_fit was evaluated so far (energy terms, det_stats, check points): the
  // work of this energy, a measure of time that does not depend on the machine.
  long work() const { return work_; }

  // E_ε(x); with gradient non-null also dE/dx (overwritten). The tasks (element rows, chunks of
  // active points, surface samples) run in parallel, each into its own buffer, summed in task
  // order: the result does not depend on the scheduling or the number of threads.
  double evaluate(const double* x, double eps, double* gradient) const;

  // The number of points of the energy (Gauss and active check points) with D <= 0 and the smallest D.
  std::pair<long, double> det_stats(const double* x) const;

  // det J_fit at every point of check grid `grid` of every patch (patch by patch, u fastest), in
  // parallel: where det[p] is empty at all of them, else (det[p] then holds the state of the fixed
  // control points) at those in the box of the patch's energy elements, the others do not depend on x.
  void update_check_dets(const double* x, int grid, std::vector<std::vector<double>>& det) const;

 private:
  // A unit of evaluate's work: the energy elements of row (a, b) = (j, k) of patch `patch`'s element
  // grid, its active points [a, b), or its surface samples.
  struct Task {
    enum class Kind { row, active, surface };
    int patch = 0;
    Kind kind = Kind::row;
    int a = 0, b = 0;
  };
  static constexpr int kActiveChunk = 2048;  // active points per task
  std::vector<Task> tasks() const;

  // For every energy element of row (row_j, row_k) of patch p's element grid, in order: J_fit at
  // its n³ Gauss points by sum factorization over the tensor-product basis, then f(g, J_fit, G) at
  // each (g: point index) which may set G = dE/dJ_fit (3 by 3; zero if not set);
  // with grad non-null the G are pulled back to the controls, grad += Σ_g G ∇N_a, by the same
  // factorization transposed, grad holding the row's controls: control (i, f1 + b, f2 + c) at row
  // i + V.count(0) (b + (q+1) c), f1, f2 the row's first functions in v and w, q the degree in v.
  template <class F>
  void for_each_element(int p, int row_j, int row_k, const Eigen::MatrixX3d& controls, Eigen::MatrixX3d* grad, F&& f) const;

  // f(A, J_fit, G) at active check points first .. last - 1 of patch p, which may set
  // G = dE/dJ_fit (zero if not set); with grad non-null (the patch's controls by 3)
  // grad += G ∇N_a for the functions there.
  template <class F>
  void for_each_active_point(int p, int first, int last, const Eigen::MatrixX3d& controls, Eigen::MatrixX3d* grad,
                             F&& f) const;

  // Patch p's control points (controls by 3): the fixed ones from the patch, the free ones from x.
  Eigen::MatrixX3d controls(int p, const double* x) const {
    Eigen::MatrixX3d C = fit_.patches[p].control;
    for (int a = 0; a < C.rows(); ++a)
      if (const int f = points_[p].free[a]; f >= 0) C.row(a) << x[3 * f], x[3 * f + 1], x[3 * f + 2];
    return C;
  }

  const Multipatch& fit_;
  const std::vector<PatchPoints>& points_;
  int unknowns_, n_;
  const std::vector<double>& anchor_;
  double anchor_weight_;
  const std::vector<std::vector<SurfaceSample>>* surface_ = nullptr;
  double scaled_floor_ = 0;
  mutable long work_ = 0;
};

// One L-BFGS solve of E_ε from x (at most kMaxLbfgsIterations iterations, and ended after the
// iteration at which energy.work() reaches work_limit); returns its iterations.
int lbfgs_solve(const SplineEnergy& energy, double eps, double* x, long work_limit);

// The energy's Gauss points of fit (p + 1 per element direction) with their normalized ball
// Jacobians, its check grids (n Gauss points per element direction, the jacobian_nodes of m
// intervals per element, 0: 3p - 1, with the coordinates of the `extra` points of the patch added
// in each direction, so the grid holds them; none active yet), its dofs, and the unknowns of the current round (choose_unknowns):
// x, 3 per unknown, with the ties of the free boundary control points.
struct UntangleSetup {
  std::vector<PatchPoints> points;
  int n = 0;          // the energy's Gauss points per element direction
  double cube = 0;    // c³: D = det J_fit c³ / det J_ball
  MultipatchDofs dofs;
  int unknowns = 0;
  std::vector<double> x;
  std::vector<double> anchor;  // 3 per unknown: a free boundary control point's fitted position, NaN inside
  double anchor_weight = 0;    // kAnchorWeight times an element's share of V_ball over h², h = cbrt(V_fit / elements)
};

UntangleSetup untangle_setup(const Multipatch& fit, const Multipatch& ball, int n, int m,
                             const std::vector<PatchPoint>& extra = {});

// Makes the global dofs marked in movable (global order; boundary ones only with boundary) the
// unknowns, in global order, with x from their first copies in work and the boundary ones
// anchored at their first copies in fit, puts into the energy the elements where one of their
// functions is nonzero (the others' terms do not depend on x) and empties the active sets.
void choose_unknowns(UntangleSetup& s, const Multipatch& fit, const Multipatch& work, const std::vector<char>& movable,
                     bool boundary);

// The global dofs whose functions are nonzero on an element within `rings` elements (in its
// patch's element grid) of a marked element (marked[p]: patch p's elements, u fastest).
std::vector<char> near_elements(const UntangleSetup& s, const Multipatch& work, const std::vector<std::vector<char>>& marked,
                                int rings);

// The elements (marked[p] as near_elements takes them) holding a check point with D <= level
// (level 0: det J_fit <= 0; det: update_check_dets of both grids) where det J_ball > 0.
std::vector<std::vector<char>> low_elements(const UntangleSetup& s, const std::array<std::vector<std::vector<double>>, 2>& det,
                                            double level);

// near_elements of the elements holding a check point with D <= level (level 0: det J_fit <= 0;
// det: update_check_dets of both grids) where det J_ball > 0.
std::vector<char> near_low(const UntangleSetup& s, const Multipatch& work,
                           const std::array<std::vector<std::vector<double>>, 2>& det, int rings, double level);

// Puts point `point` of check grid `grid` of patch p into the energy with normalize = J_ball⁻¹ c
// and the weight of a mean energy Gauss point of its element (its parameter volume / n³) times
// det J_ball.
void activate(UntangleSetup& s, const Multipatch& ball, int p, int grid, int point);

// The points of check grid `grid` with det J_fit <= 0 (det: update_check_dets) and the smallest D there
// (where det J_ball > 0).
std::pair<long, double> check_stats(const UntangleSetup& s, int grid, const std::vector<std::vector<double>>& det);

// Puts into the energy the points of check grid `grid` (det: update_check_dets) not in it yet where
// det J_ball > 0 and D <= level, on the elements of the energy; returns how many.
long activate_low(UntangleSetup& s, const Multipatch& ball, int grid, const std::vector<std::vector<double>>& det,
                  double level = kActiveBelow);

// activate_low on both check grids (det: update_check_dets of each); returns how many joined.
long activate_low(UntangleSetup& s, const Multipatch& ball, const std::array<std::vector<std::vector<double>>, 2>& det,
                  double level);

// net with its control points that are unknowns of points (PatchPoints::free) at x.
Multipatch with_unknowns(Multipatch net, const std::vector<PatchPoints>& points, const std::vector<double>& x);

// Puts into the energy every det J node on a boundary side of ball (the
// sphere) on the elements of the energy, where det J_ball > 0: when boundary control points move,
// det J there is no longer tied to the Gauss points below it.
void activate_boundary_sides(UntangleSetup& s, const Multipatch& ball);

// det J_fit on both check grids at x (update_check_dets), their folded points and smallest D.
void measure_checks(const UntangleSetup& s, const SplineEnergy& energy, const double* x,
                    std::array<std::vector<std::vector<double>>, 2>& det, long& gauss_bad, double& gauss_min,
                    long& node_bad, double& node_min);

// Makes every interior global dof of net an unknown (choose_unknowns, from net) and measures both
// check grids there (measure_checks); returns the work that took.
long measure_all(UntangleSetup& s, const Multipatch& net, std::array<std::vector<std::vector<double>>, 2>& det,
                 long& gauss_bad, double& gauss_min, long& node_bad, double& node_min);

}  // namespace ballmap::detail
