// SPDX-License-Identifier: GPL-3.0-or-later
// `ballmap map`: check, map (Alg. 1-4), measure the distortion, then write every output.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <sstream>

#include "ballmap/core/boundary.h"
#include "ballmap/core/distortion.h"
#include "ballmap/core/normalize.h"
#include "ballmap/core/check.h"
#include "ballmap/core/tet_mesh.h"
#include "ballmap/core/error.h"
#include "ballmap/flipfix/flip_repair.h"
#include "ballmap/io/morph.h"
#include "ballmap/io/svg_histogram.h"
#include "ballmap/param/volume_param.h"
#include "commands.h"
#include "map_report.h"

namespace ballmap::app {

namespace {

SphereMethod parse_sphere_method(const std::string& name) {
  if (name == "conformal") return SphereMethod::Conformal;
  if (name == "diffusion") return SphereMethod::Diffusion;
  if (name == "progressive") return SphereMethod::Progressive;
  throw InputError("", "--sphere-method must be 'progressive', 'conformal' or 'diffusion', not '" + name + "'");
}

void print_repair(const FlipRepairReport& f) {
  std::cerr << "[flipfix     ] inverted tets " << f.inverted_before << " -> " << f.inverted_after
            << ", folded triangles " << f.folded_before << " -> " << f.folded_after << ", " << f.clusters
            << " clusters, " << f.vertices_moved << " vertices moved, " << f.seconds << " s\n";
}

// A place where a result did not converge: what is there, the tet numbered as in the input
// (-1 if none), a point in input coordinates; as text for the stderr line and JSON for the report.
struct Fault {
  std::string what;
  int tet = -1;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  std::string text() const {
    std::ostringstream s;
    s << what;
    if (tet >= 0) s << " " << tet;
    s << " near x = (" << point.x() << ", " << point.y() << ", " << point.z() << ") in input coordinates";
    return s.str();
  }
  nlohmann::json to_json() const {
    return {{"what", what}, {"tet", tet >= 0 ? nlohmann::json(tet) : nlohmann::json(nullptr)},
            {"point", {point.x(), point.y(), point.z()}}};
  }
};

// The first defect the flip repair left: the first inverted tet (inverted: #T flags of the final
// map), else the first folded boundary triangle (f.remaining_faces, rows of boundary_faces(T)),
// at its centroid in input coordinates (input: #V by 3); tets numbered from index_base.
std::optional<Fault> first_repair_fault(const FlipRepairReport& f, const std::vector<char>& inverted,
                                        const RowMatrixX3d& input, const RowMatrixX4i& T, int index_base) {
  const auto t = std::find(inverted.begin(), inverted.end(), 1);
  if (t != inverted.end()) {
    const int k = static_cast<int>(t - inverted.begin());
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int j = 0; j < 4; ++j) c += input.row(T(k, j)).transpose() / 4;
    return Fault{"first inverted tet", k + index_base, c};
  }
  if (!f.remaining_faces.empty()) {
    const RowMatrixX3i F = boundary_faces(T);
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int j = 0; j < 3; ++j) c += input.row(F(f.remaining_faces.front(), j)).transpose() / 3;
    return Fault{"first folded boundary triangle", -1, c};
  }
  return std::nullopt;
}

std::string repair_left_text(const FlipRepairReport& f) {
  return "flip repair left " + std::to_string(f.inverted_after) + " inverted tets and " +
         std::to_string(f.folded_after) + " folded triangles";
}

// Where OMT did not converge: the first empty cell, else the cell of the largest relative mass
// error |w_u - A_u| / A_u, at its vertex in input coordinates (input: #V by 3). None if the result
// has no cell volumes.
std::optional<Fault> omt_fault(const OmtResult& omt, const Eigen::VectorXd& masses, const RowMatrixX3d& input) {
  if (omt.volumes.size() != masses.size() || masses.size() == 0) return std::nullopt;
  for (Eigen::Index u = 0; u < masses.size(); ++u)
    if (!(omt.volumes[u] > 0)) return Fault{"first empty cell", -1, input.row(u).transpose()};
  Eigen::Index worst = 0;
  ((omt.volumes - masses).cwiseAbs().cwiseQuotient(masses)).maxCoeff(&worst);
  return Fault{"largest cell error", -1, input.row(worst).transpose()};
}

void print_progress(const std::string& stage, int iteration, double residual, double seconds) {
  char line[160];
  std::snprintf(line, sizeof line, "[%-12s] iteration %3d  residual %.3e  %7.2f s", stage.c_str(), iteration, residual,
                seconds);
  std::cerr << line << "\n";
}

// The ball mesh: ball coordinates as points, the input coordinates (and the harmonic image
// where known) as point data, per-tet log volume ratio and inversion flag as cell data.
MeshFile ball_mesh_file(const TetMesh& ball, const RowMatrixX3d& input_coordinates, const RowMatrixX3d* harmonic,
                        const MapDistortion& d) {
  MeshFile f;
  f.mesh = ball;
  f.point_data.push_back({"source", input_coordinates});
  if (harmonic) f.point_data.push_back({"harmonic", *harmonic});
  f.cell_data.push_back({"log_volume_ratio", d.log_volume_ratio});
  Eigen::VectorXd inverted(d.inverted.size());
  for (size_t t = 0; t < d.inverted.size(); ++t) inverted[t] = d.inverted[t];
  f.cell_data.push_back({"inverted", inverted});
  return f;
}

std::vector<double> finite_values(const Eigen::VectorXd& v) {
  std::vector<double> out;
  for (double x : v)
    if (std::isfinite(x)) out.push_back(x);
  return out;
}

// p95 of |log volume ratio| over the positively oriented tets: the flip repair's target measure.
double p95_abs(const Eigen::VectorXd& log_ratio) {
  std::vector<double> v = finite_values(log_ratio);
  for (double& x : v) x = std::abs(x);
  return describe(std::move(v)).p95;
}

void write_histograms(const std::string& dir, const std::string& model, const MapDistortion& harmonic,
                      const MapDistortion& omt) {
  std::filesystem::create_directories(dir);
  const std::vector<HistogramPanel> panels = {
      {"(a) volume distortion, harmonic map", "log(vol(image) / vol(source))", finite_values(harmonic.log_volume_ratio), 0},
      {"(b) volume distortion, OMT map", "log(vol(image) / vol(source))", finite_values(omt.log_volume_ratio), 0},
      {"(c) angle distortion, harmonic map", "log(angle(image) / angle(source))", harmonic.log_angle_ratio, 1},
      {"(d) angle distortion, OMT map", "log(angle(image) / angle(source))", omt.log_angle_ratio, 1},
  };
  write_distortion_histograms_svg(dir + "/distortion.svg", model + ": volume and angle distortion", panels);
}

}  // namespace

int run_map(const MapCommand& cmd) {
  BallMapOptions options;
  options.sphere.method = parse_sphere_method(cmd.sphere_method);
  options.omt.tolerance = cmd.tolerance;
  options.omt.max_iterations = cmd.max_iterations;
  if (cmd.morph_frames == 1) throw InputError("", "--morph needs at least 2 frames");

  const MeshFile input = load_checked_mesh(cmd.in, cmd.surface);
  BallMapResult r = volume_preserving_map(input.mesh, options, print_progress);
  const MapDistortion harmonic = map_distortion(r.source, r.harmonic.X);
  // A map whose OMT did not converge is not repaired: it fails whatever the repair does, and the
  // repair of a squeezed map can take minutes.
  const bool repair_run = cmd.repair && r.omt.converged;
  FlipRepairReport repair;
  MapDistortion before_repair;
  if (repair_run) {
    before_repair = map_distortion(r.source, r.ball);
    repair = repair_flips(r.source, r.ball, r.boundary_vertices);
    print_repair(repair);
  }
  const MapDistortion final_map = map_distortion(r.source, r.ball);

  // With --no-repair only OMT counts: the inverted tets are then what the user asked to see.
  const bool repaired = !repair_run || (repair.inverted_after == 0 && repair.folded_after == 0);
  const bool converged = r.omt.converged && repaired;
  std::string reason;
  std::optional<Fault> fault;
  if (!converged) {
    std::ostringstream s;
    if (r.omt.converged)
      s << "OMT converged after " << r.omt.iterations << " iterations";
    else
      s << "OMT stopped after " << r.omt.iterations << " of " << cmd.max_iterations << " iterations";
    s << " at max relative cell error " << r.omt.max_rel_error << " (tolerance " << cmd.tolerance << ")";
    if (!r.omt.converged) s << ", " << r.omt.empty_cells << " empty cells";
    if (repaired && (fault = omt_fault(r.omt, r.masses, input.mesh.V))) s << " (" << fault->text() << ")";
    if (cmd.repair && !repair_run) s << "; flip repair not run";
    if (repair_run) {
      s << "; " << repair_left_text(repair);
      if (!repaired && (fault = first_repair_fault(repair, final_map.inverted, input.mesh.V, input.mesh.T,
                                                   input.index_base)))
        s << " (" << fault->text() << ")";
    }
    reason = s.str();
  }

  if (converged || cmd.keep_unconverged) {
    write_mesh(cmd.out, ball_mesh_file(TetMesh{r.ball, r.source.T}, r.normalization.to_input(r.source.V),
                                       &r.harmonic.X, final_map));
    std::cerr << "wrote " << cmd.out << "\n";
  }
  if (!cmd.report.empty()) {
    nlohmann::json report = map_report(r, harmonic, final_map);
    report["input"]["file"] = cmd.in;
    report["map"]["converged"] = converged;
    if (!converged) {
      report["map"]["not_converged"] = reason;
      report["map"]["not_converged_at"] = fault ? fault->to_json() : nlohmann::json(nullptr);
    }
    if (repair_run) {
      report["map"]["flipfix"] = flipfix_to_json(repair);
      report["map"]["before_repair"] = {{"inverted_tets", before_repair.inverted_tets},
                                        {"volume_distortion", stats_to_json(before_repair.volume)},
                                        {"p95_abs_log_volume_ratio", p95_abs(before_repair.log_volume_ratio)},
                                        {"angle_distortion", stats_to_json(before_repair.angle)}};
      report["map"]["p95_abs_log_volume_ratio"] = p95_abs(final_map.log_volume_ratio);
    }
    write_report(cmd.report, report);
  }
  if (converged || cmd.keep_unconverged) {
    if (!cmd.svg_dir.empty()) {
      write_histograms(cmd.svg_dir, std::filesystem::path(cmd.in).stem().string(), harmonic, final_map);
      std::cerr << "wrote " << cmd.svg_dir << "/distortion.svg\n";
    }
    if (cmd.morph_frames > 0) {
      const std::filesystem::path out(cmd.out);
      const std::string dir = (out.parent_path() / (out.stem().string() + "-morph")).string();
      const MorphSequence m = write_morph_sequence(dir, out.stem().string(), r.source, r.ball, cmd.morph_frames);
      std::cerr << "wrote " << m.collection << " (" << m.frames.size() << " frames)\n";
    }
  }
  if (!converged) {
    print_not_converged(cmd.in + ": " + reason);
    return kExitNotConverged;
  }
  return kExitOk;
}

BallMeshFile load_ball_mesh(const std::string& in) {
  // The ball mesh itself may hold inverted tets (that is what is repaired): the checks apply
  // to the solid its 'source' array describes.
  BallMeshFile b;
  b.file = read_mesh(in);
  const auto source_array = std::find_if(b.file.point_data.begin(), b.file.point_data.end(),
                                         [](const DataArray& a) { return a.name == "source"; });
  if (source_array == b.file.point_data.end() || source_array->values.cols() != 3)
    throw InputError(in, "has no 3-component point array 'source' (write the ball mesh with `ballmap map`)");
  b.input = source_array->values;
  TetMesh solid{b.input, b.file.mesh.T};
  const CheckResult check = check_mesh(solid, in + " (point array 'source')", CheckOptions{b.file.index_base});
  if (check.reoriented || solid.num_vertices() != b.file.mesh.num_vertices())
    throw InputError(in, "the 'source' solid needed repairs (reorientation or unused vertices): not a ball mesh "
                         "written by `ballmap map`");
  b.source = normalized(solid);
  return b;
}

int run_repair(const std::string& in, const std::string& out, bool keep_unconverged) {
  const BallMeshFile b = load_ball_mesh(in);
  RowMatrixX3d ball = b.file.mesh.V;
  const FlipRepairReport f = repair_flips(b.source, ball, boundary_vertices(boundary_faces(b.file.mesh.T)));
  print_repair(f);
  const MapDistortion d = map_distortion(b.source, ball);
  const bool repaired = f.inverted_after == 0 && f.folded_after == 0;
  if (repaired || keep_unconverged) {
    MeshFile result = ball_mesh_file(TetMesh{ball, b.file.mesh.T}, b.input, nullptr, d);
    for (const DataArray& a : b.file.point_data)
      if (a.name != "source") result.point_data.push_back(a);
    write_mesh(out, result);
    std::cerr << "wrote " << out << "\n";
  }
  if (!repaired) {
    std::string reason = in + ": " + repair_left_text(f);
    if (const std::optional<Fault> fault = first_repair_fault(f, d.inverted, b.input, b.file.mesh.T, b.file.index_base))
      reason += " (" + fault->text() + ")";
    print_not_converged(reason);
    return kExitNotConverged;
  }
  return kExitOk;
}

}  // namespace ballmap::app
