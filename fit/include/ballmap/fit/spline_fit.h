// SPDX-License-Identifier: GPL-3.0-or-later
// Fitting the inverse map (ball -> solid): Gauss samples located in the ball mesh, then one penalized
// least-squares problem on the merged control net of a ball layout (sparse Cholesky, CHOLMOD).
#pragma once

#include <vector>

#include "ballmap/core/tet_mesh.h"
#include "ballmap/core/multipatch.h"

namespace ballmap {

class BallLocator;  // ball_locator.h

enum class BallLayout { seven, single };

// A number per element of every patch of a multipatch: factors[p][i + n_u (j + n_v k)] for element
// (i, j, k) of patch p (knot spans of nonzero length, n_u by n_v by n_w).
using ElementFactors = std::vector<std::vector<double>>;

// The exact map of patch `patch` of the layout (cubed_sphere_map or single_patch_ball_map).
Eigen::Vector3d ball_layout_map(BallLayout layout, int patch, const Eigen::Vector3d& uvw);
// The layout as a spline multipatch (cubed_sphere_ball or single_patch_ball).
Multipatch ball_layout(BallLayout layout, int degree, int elements);

// The sample points of a fit on `net`: the q³ Gauss points of every element of every patch, patch
// by patch in for_each_gauss_point order. patch, weight: #S; uvw: #S by 3.
void fit_sample_points(const Multipatch& net, int q, Eigen::VectorXi& patch, RowMatrixX3d& uvw, Eigen::VectorXd& weight);

// The spline with the bases and topology of `net` minimizing
//   E(x) = Σ_s w_s |x(ξ_s) - y_s|² + λ Σ_patches ∫ |D²x|² dξ,
// ξ_s, w_s the Gauss samples of fit_sample_points(net, q) and y_s = Y.row(s) (#S by 3), D²x the
// full Hessian (Frobenius norm) in the parameters. The unknowns are the control points of the
// merged net: the control points the interfaces of `net` identify are one unknown, so the result
// is C0 and its interface control points coincide bit for bit. Both terms are lengths squared
// times parameter volume (the parameter domains have unit size), so λ is dimensionless without a
// length scale, and the fit commutes with scaling and with affine maps of Y. Needs q >= degree + 1
// (the data term is then the exact L² mass matrix, positive definite). residuals (optional, #S): |x(ξ_s) - y_s|. Throws std::invalid_argument on bad q,
// λ < 0 or a wrong number of rows of Y.
// With smoothing_span > 0 the penalty is λ Σ_elements (h_u h_v h_w / smoothing_span³)^(4/3) ∫_e |D²x|²,
// h_d the element's knot spans: relative to the data term the same on every element when the
// knot lines are graded (it acts at the scale of the element), λ on elements of span smoothing_span.
// element_smoothing (empty, or one vector per patch with a factor >= 1 per element, u fastest, as
// ElementFactors) multiplies each element's penalty. Throws std::invalid_argument on wrong sizes or
// a factor < 1.
Multipatch fit_least_squares(const Multipatch& net, int q, const RowMatrixX3d& Y, double smoothing,
                             Eigen::VectorXd* residuals = nullptr, double smoothing_span = 0,
                             const ElementFactors& element_smoothing = {});

// The inverse map ball -> solid at the points X (#X by 3, in the closed unit ball) of the ball
// mesh `ball` with vertex images `source`: X pulled onto the polyhedron
// (BallLocator::pull_onto_polyhedron), located, and the source positions interpolated there
// (#X by 3). The sphere goes onto the input's boundary surface. in_gap (optional): how many points
// lay beyond the polyhedron.
RowMatrixX3d inverse_map_at(const TetMesh& ball, const RowMatrixX3d& source, const RowMatrixX3d& X,
                            long* in_gap = nullptr);
// The same with a locator of the ball mesh built once for several calls.
RowMatrixX3d inverse_map_at(const BallLocator& ball, const RowMatrixX3d& source, const RowMatrixX3d& X,
                            long* in_gap = nullptr);

struct FitOptions {
  BallLayout layout = BallLayout::seven;
  int degree = 3;
  int elements = 8;  // per patch direction
  int samples = 0;   // Gauss points per element direction; 0: degree + 1
  // λ of fit_least_squares. The sampled map is piecewise linear (kinks across tet faces, strongest
  // where flip repair moved vertices), and a weakly penalized fit overshoots at the kinks (λ = 0
  // and 1e-10 can leave det J <= 0 at Gauss points); untangle_spline removes such folds without
  // moving the boundary. The penalty's price is a bias of about 4.5·√λ·|D²x| in layers of width
  // λ^(1/4) along the patch sides (its natural boundary condition D²x = 0), so the boundary error
  // grows with λ.
  double smoothing = 1e-7;
  // fit_least_squares's smoothing_span (0: 1 / elements, the span of the uniform layout, where the
  // penalty is then the plain λ ∫|D²x|²).
  double smoothing_span = 0;
};

struct FitStats {
  long samples = 0;
  long outside = 0;  // samples in the gap between the polyhedral ball mesh and the sphere (inverse_map_at)
  int control_points = 0;  // unknowns of the merged net
  double rms_residual_rel = 0, max_residual_rel = 0;  // |x(ξ_s) - y_s| over the source bounding-box diagonal
  double seconds = 0;
};

// Fits the inverse of the ball map: ball.V (#V by 3) the ball positions, ball.T its tets, source
// (#V by 3) the positions of the same vertices in the solid. Samples y_s = inverse_map_at the
// ball points ball_layout_map(patch_s, ξ_s), then fit_least_squares on
// ball_layout(layout, degree, elements). Throws std::invalid_argument on
// mismatched sizes or bad options.
Multipatch fit_inverse_map(const TetMesh& ball, const RowMatrixX3d& source, const FitOptions& options = {},
                           FitStats* stats = nullptr);
// The same on the layout `net` instead of ball_layout(options.layout, options.degree,
// options.elements): a multipatch of options.layout with the same patches, e.g. a cubed_sphere_ball
// on graded knot lines (options.degree and options.elements are not used).
// element_smoothing: fit_least_squares's.
Multipatch fit_inverse_map(const TetMesh& ball, const RowMatrixX3d& source, const Multipatch& net,
                           const FitOptions& options, FitStats* stats = nullptr,
                           const ElementFactors& element_smoothing = {});

}  // namespace ballmap
