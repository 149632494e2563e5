# SPDX-License-Identifier: GPL-3.0-or-later
# fit/: the spline fit of the inverse map on the B-spline types of core/: the cubed-sphere layouts
# of the unit ball, quadrature and det J statistics, untangling, iga-check; the formats are in io/.
add_library(ballmap_fit STATIC
  src/gauss_legendre.cpp
  src/interpolate.cpp
  src/jacobian_stats.cpp
  src/jacobian_certificate.cpp  # det J > 0 proved per element (Bernstein coefficients)
  src/cubed_sphere.cpp
  src/boundary_error.cpp
  src/boundary_refinement.cpp  # error-driven knot lines of the seven-patch layout
  src/ball_locator.cpp src/spline_fit.cpp src/spline_quality.cpp
  # isoparametric Poisson check (iga-check)
  src/multipatch_dofs.cpp
  src/iga_basis.cpp
  src/element_quadrature.cpp
  src/refinement_operator.cpp  # prolongation of uniform refinement (the PCG levels' multigrid)
  src/iga_poisson.cpp
  src/iga_check.cpp
  src/spline_energy.cpp  # the energy of the three passes below (Ceres L-BFGS)
  src/spline_untangle.cpp  # Garanzha et al.'s untangling of a fit, and its quality pass
  src/surface_fit.cpp  # the fit's boundary pulled onto the input surface
  src/fit_spline.cpp  # the whole fit as one call
)
target_include_directories(ballmap_fit PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# core: the B-spline types, UnionFind. fit/ does not depend on io/.
target_link_libraries(ballmap_fit PUBLIC Eigen3::Eigen ballmap_core)
# TBB: parallel point location.
target_link_libraries(ballmap_fit PRIVATE TBB::tbb)
# CHOLMOD: the Poisson stiffness solve (whose element assembly also runs on TBB).
target_link_libraries(ballmap_fit PRIVATE CHOLMOD)
# CGAL: the AABB tree of the input surface for the boundary error of a fit (boundary_error.cpp only).
target_link_libraries(ballmap_fit PRIVATE CGAL::CGAL)
target_link_libraries(ballmap_fit PRIVATE Ceres::ceres ballmap_work_limit)  # the L-BFGS solves of spline_energy.cpp
