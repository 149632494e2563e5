// SPDX-License-Identifier: GPL-3.0-or-later
#include "mfem_oracle.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

#include <mfem.hpp>

namespace ballmap::mfem_oracle {

namespace {

// The NURBS element of the mesh's nodes, with its patch, knot vectors and knot spans set.
const mfem::NURBSFiniteElement& nurbs_element(const mfem::Mesh& mesh, int e) {
  const auto* fe = dynamic_cast<const mfem::NURBSFiniteElement*>(mesh.GetNodes()->FESpace()->GetFE(e));
  if (!fe) throw std::runtime_error("MFEM element " + std::to_string(e) + " is not a NURBS element");
  return *fe;
}

// The points ξ = (a, b, c)/(n-1) of the reference cube.
mfem::IntegrationRule grid(int n) {
  mfem::IntegrationRule rule(n * n * n);
  for (int c = 0, i = 0; c < n; ++c)
    for (int b = 0; b < n; ++b)
      for (int a = 0; a < n; ++a, ++i) rule.IntPoint(i).Set3(a / (n - 1.0), b / (n - 1.0), c / (n - 1.0));
  return rule;
}

}  // namespace

mfem::Mesh load(const std::string& path) {
  mfem::Mesh mesh = mfem::Mesh::LoadFromFile(path, 1, 1);
  if (!mesh.NURBSext || !mesh.GetNodes()) throw std::runtime_error(path + ": MFEM reads no NURBS mesh from it");
  return mesh;
}

GeometryComparison compare_geometry(mfem::Mesh& mesh, const Multipatch& mp, int n) {
  if (n < 2) throw std::invalid_argument("compare_geometry: n < 2");
  if (mesh.NURBSext->GetNP() != static_cast<int>(mp.patches.size()))
    throw std::invalid_argument("compare_geometry: MFEM has " + std::to_string(mesh.NURBSext->GetNP()) + " patches, ours " +
                                std::to_string(mp.patches.size()));
  const mfem::IntegrationRule points = grid(n);
  GeometryComparison out;
  out.points_per_patch.assign(mp.patches.size(), 0);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  mfem::Vector x;
  for (int e = 0; e < mesh.GetNE(); ++e) {
    const mfem::NURBSFiniteElement& fe = nurbs_element(mesh, e);
    const int p = mesh.NURBSext->GetElementPatch(e);
    const int* ijk = fe.GetIJK();
    mfem::ElementTransformation& T = *mesh.GetElementTransformation(e);
    for (int i = 0; i < points.GetNPoints(); ++i) {
      const mfem::IntegrationPoint& ip = points.IntPoint(i);
      const double xi[3] = {ip.x, ip.y, ip.z};
      Eigen::Vector3d uvw;
      for (int d = 0; d < 3; ++d) {
        const mfem::KnotVector& kv = *fe.KnotVectors()[d];
        uvw[d] = kv.GetKnotLocation(xi[d], ijk[d] + kv.GetOrder());
      }
      T.Transform(ip, x);
      const Eigen::Vector3d ours = mp.patches[p].point(uvw);
      out.max_distance = std::max(out.max_distance, (Eigen::Vector3d(x(0), x(1), x(2)) - ours).norm());
      lo = lo.cwiseMin(ours);
      hi = hi.cwiseMax(ours);
      ++out.points_per_patch[p];
    }
  }
  out.diagonal = (hi - lo).norm();
  return out;
}

JacobianRange jacobian_range(mfem::Mesh& mesh, int n) {
  JacobianRange out;
  out.min_det = out.min_scaled = std::numeric_limits<double>::infinity();
  out.elements = mesh.GetNE();
  std::optional<mfem::IntegrationRule> points;
  if (n >= 2) points = grid(n);
  for (int e = 0; e < mesh.GetNE(); ++e) {
    mfem::ElementTransformation& T = *mesh.GetElementTransformation(e);
    const int order = mesh.GetNodes()->FESpace()->GetFE(e)->GetOrder();
    const mfem::IntegrationRule& gauss = mfem::IntRules.Get(mfem::Geometry::CUBE, 2 * order + 1);
    for (const mfem::IntegrationRule* rule : std::array<const mfem::IntegrationRule*, 2>{&gauss, points ? &*points : nullptr}) {
      if (!rule) continue;
      for (int i = 0; i < rule->GetNPoints(); ++i) {
        T.SetIntPoint(&rule->IntPoint(i));
        const mfem::DenseMatrix& J = T.Jacobian();
        const double det = J.Det();
        double lengths = 1;
        for (int d = 0; d < 3; ++d) lengths *= std::sqrt(J(0, d) * J(0, d) + J(1, d) * J(1, d) + J(2, d) * J(2, d));
        out.min_det = std::min(out.min_det, det);
        out.min_scaled = std::min(out.min_scaled, det / lengths);
        ++out.points;
      }
    }
  }
  return out;
}

PoissonResult solve_poisson(mfem::Mesh& mesh) {
  mfem::Vector lo, hi;
  mesh.GetBoundingBox(lo, hi);
  mfem::Vector centre(lo);
  centre += hi;
  centre *= 0.5;
  mfem::Vector half(hi);
  half -= lo;
  const double r = 0.5 * half.Norml2();
  constexpr double a = 1, b = 2, c = 1.5;
  auto exact = [&](const mfem::Vector& x) {
    return std::sin(a * (x(0) - centre(0)) / r + 0.3) * std::sin(b * (x(1) - centre(1)) / r + 0.2) *
           std::sin(c * (x(2) - centre(2)) / r + 0.1);
  };
  mfem::FunctionCoefficient u(exact);
  mfem::FunctionCoefficient f([&](const mfem::Vector& x) { return (a * a + b * b + c * c) / (r * r) * exact(x); });

  mfem::FiniteElementSpace fes(&mesh, mesh.GetNodes()->OwnFEC());
  PoissonResult out;
  out.dofs = fes.GetTrueVSize();
  // p + 1 Gauss points per direction, as usual in isogeometric analysis (MFEM's default rule for
  // a NURBS geometry has about twice as many).
  const mfem::IntegrationRule& rule = mfem::IntRules.Get(mfem::Geometry::CUBE, 2 * fes.GetMaxElementOrder() + 1);
  const auto with_rule = [&](auto* integrator) {
    integrator->SetIntRule(&rule);
    return integrator;
  };

  // The boundary values: those of the L2 projection of u.
  mfem::GridFunction x(&fes);
  x = 0.0;
  {
    mfem::BilinearForm m(&fes);
    m.AddDomainIntegrator(with_rule(new mfem::MassIntegrator));
    m.Assemble();
    m.Finalize();
    mfem::LinearForm mu(&fes);
    mu.AddDomainIntegrator(with_rule(new mfem::DomainLFIntegrator(u)));
    mu.Assemble();
    mfem::GSSmoother gs(m.SpMat());
    mfem::PCG(m.SpMat(), gs, mu, x, 0, 4000, 1e-28, 0.0);
  }
  mfem::Array<int> ess_bdr(mesh.bdr_attributes.Max());
  ess_bdr = 1;
  mfem::Array<int> ess_dofs;
  fes.GetEssentialTrueDofs(ess_bdr, ess_dofs);

  mfem::LinearForm rhs(&fes);
  rhs.AddDomainIntegrator(with_rule(new mfem::DomainLFIntegrator(f)));
  rhs.Assemble();
  mfem::BilinearForm k(&fes);
  k.AddDomainIntegrator(with_rule(new mfem::DiffusionIntegrator));
  k.Assemble();
  mfem::OperatorPtr A;
  mfem::Vector B, X;
  k.FormLinearSystem(ess_dofs, x, rhs, A, X, B);
  mfem::GSSmoother gs(*A.As<mfem::SparseMatrix>());
  mfem::CGSolver cg;
  cg.SetOperator(*A);
  cg.SetPreconditioner(gs);
  cg.SetRelTol(1e-12);
  cg.SetMaxIter(20000);
  cg.SetPrintLevel(0);
  cg.Mult(B, X);
  k.RecoverFEMSolution(X, rhs, x);
  out.iterations = cg.GetNumIterations();
  out.converged = cg.GetConverged();

  const int order = 2 * fes.GetMaxElementOrder() + 3;
  const mfem::IntegrationRule* rules[mfem::Geometry::NumGeom] = {};
  rules[mfem::Geometry::CUBE] = &mfem::IntRules.Get(mfem::Geometry::CUBE, order);
  out.l2_error = x.ComputeL2Error(u, rules);
  mfem::GridFunction zero(&fes);
  zero = 0.0;
  out.l2_relative = out.l2_error / zero.ComputeL2Error(u, rules);
  return out;
}

}  // namespace ballmap::mfem_oracle
