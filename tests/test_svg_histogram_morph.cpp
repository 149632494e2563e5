// SPDX-License-Identifier: GPL-3.0-or-later
// Pictures and animations: the SVG distortion histograms (Figs. 14–16) and the volumetric
// morphing sequence (§5.2) as .vtu frames with a ParaView .pvd collection.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <numeric>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "ballmap/core/geometry.h"
#include "ballmap/io/mesh_io.h"
#include "ballmap/io/morph.h"
#include "ballmap/io/svg_histogram.h"
#include "test_meshes.h"

using namespace ballmap;
using ballmap::testing::cube_grid;

namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::filesystem::path fresh_dir(const std::string& name) {
  const auto dir = std::filesystem::path(::testing::TempDir()) / ("ballmap_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// True when every element of the document is closed in order (XML declaration skipped).
bool tags_balance(const std::string& xml) {
  std::vector<std::string> open;
  for (size_t at = xml.find('<'); at != std::string::npos; at = xml.find('<', at + 1)) {
    const size_t end = xml.find('>', at);
    if (end == std::string::npos) return false;
    const std::string tag = xml.substr(at + 1, end - at - 1);
    if (tag.empty() || tag[0] == '?' || tag[0] == '!') continue;
    const std::string name = tag.substr(tag[0] == '/', tag.find_first_of(" \t\n/", 1) - (tag[0] == '/'));
    if (tag[0] == '/') {
      if (open.empty() || open.back() != name) return false;
      open.pop_back();
    } else if (tag.back() != '/') {
      open.push_back(name);
    }
  }
  return open.empty();
}

// Debian's python3 parses the file with xml.etree (skipped where there is none).
void expect_python_parses(const std::string& path) {
  if (!std::filesystem::exists("/usr/bin/python3")) return;
  const std::string command =
      "/usr/bin/python3 -c \"import sys, xml.etree.ElementTree as E; E.parse(sys.argv[1])\" '" + path + "'";
  EXPECT_EQ(std::system(command.c_str()), 0) << path;
}

struct Bar {
  long count;
  double height;
};

// The bars of the SVG by panel index, from their data-panel, data-count and height attributes.
std::map<int, std::vector<Bar>> bars_by_panel(const std::string& svg) {
  static const std::regex bar(
      "<rect class=\"bar\" data-panel=\"(\\d+)\" data-count=\"(\\d+)\"[^>]* height=\"([0-9.]+)\"");
  std::map<int, std::vector<Bar>> bars;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), bar); it != std::sregex_iterator(); ++it)
    bars[std::stoi((*it)[1])].push_back({std::stol((*it)[2]), std::stod((*it)[3])});
  return bars;
}

std::vector<double> spread(int n, double center, double width) {
  std::vector<double> v(n);
  for (int i = 0; i < n; ++i) v[i] = center + width * std::sin(1.3 * i) * std::abs(std::cos(0.7 * i));
  return v;
}

std::vector<HistogramPanel> figure_panels() {
  std::vector<double> harmonic_angles = spread(1800, 0.0, 0.8);
  harmonic_angles.push_back(std::numeric_limits<double>::quiet_NaN());
  return {{"(a) volume, harmonic map", "log(volume ratio)", spread(300, -0.4, 2.0), 0},
          {"(b) volume, OMT", "log(volume ratio)", spread(300, 0.0, 0.1), 0},
          {"(c) angle, harmonic map", "log(angle ratio)", harmonic_angles, 1},
          {"(d) angle, OMT <&>", "log(angle ratio)", spread(1800, 0.0, 0.3), 1}};
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Histograms

TEST(Histogram, CountsEveryValueInRangeOnce) {
  const Histogram h = histogram({0, 0.1, 0.25, 0.5, 0.99, 1.0, -0.01, 1.01, std::nan("")}, 0, 1, 4);
  EXPECT_EQ(h.counts, (std::vector<long>{2, 1, 1, 2}));  // 1.0 falls in the last, closed bin
  EXPECT_THROW(histogram({}, 1, 1, 4), std::invalid_argument);
  EXPECT_THROW(histogram({}, 0, 1, 0), std::invalid_argument);
}

TEST(SvgHistogram, TwoByTwoFigureIsWellFormedWithProportionalBars) {
  const std::vector<HistogramPanel> panels = figure_panels();
  HistogramFigureOptions options;
  options.bins = 40;
  const auto dir = fresh_dir("svg");
  const std::string path = (dir / "duck_distortion.svg").string();
  write_distortion_histograms_svg(path, "Duck: harmonic map vs OMT", panels, options);
  const std::string svg = read_text(path);
  EXPECT_EQ(svg, distortion_histograms_svg("Duck: harmonic map vs OMT", panels, options));
  EXPECT_TRUE(tags_balance(svg));
  expect_python_parses(path);
  EXPECT_NE(svg.find("(d) angle, OMT &lt;&amp;&gt;"), std::string::npos);
  EXPECT_NE(svg.find("1 non-finite left out"), std::string::npos);
  EXPECT_NE(svg.find("n = 300, mean = "), std::string::npos);
  EXPECT_NE(svg.find(">count</text>"), std::string::npos);

  const auto bars = bars_by_panel(svg);
  ASSERT_EQ(bars.size(), 4u);
  for (const auto& [panel, list] : bars) {
    ASSERT_EQ(list.size(), 40u) << "panel " << panel;
    long total = 0, largest = 0;
    double tallest = 0;
    for (const Bar& b : list) {
      total += b.count;
      if (b.count > largest) largest = b.count, tallest = b.height;
    }
    size_t finite = 0;
    for (double v : panels[panel].values) finite += std::isfinite(v);
    EXPECT_EQ(total, static_cast<long>(finite)) << "panel " << panel;
    for (const Bar& b : list)
      EXPECT_NEAR(b.height, tallest * b.count / largest, 2e-3) << "panel " << panel;
  }
}

TEST(SvgHistogram, PanelsOfARowShareTheirBins) {
  // Values 0..9 and 10..19 in one row: the shared range covers both, so the first panel's
  // counts sit in the lower bins and the second's in the upper ones.
  std::vector<double> low(10), high(10);
  std::iota(low.begin(), low.end(), 0.0);
  std::iota(high.begin(), high.end(), 10.0);
  HistogramFigureOptions options;
  options.bins = 4;
  const auto bars = bars_by_panel(distortion_histograms_svg("t", {{"low", "x", low, 0}, {"high", "x", high, 0}}, options));
  std::vector<long> a, b;
  for (const Bar& bar : bars.at(0)) a.push_back(bar.count);
  for (const Bar& bar : bars.at(1)) b.push_back(bar.count);
  EXPECT_EQ(a, (std::vector<long>{5, 5, 0, 0}));
  EXPECT_EQ(b, (std::vector<long>{0, 0, 5, 5}));
}

TEST(SvgHistogram, FarTailsGoToTheEndBins) {
  // 0.005, 0.015, ..., 0.995, 1 and one value at 100: with tail_fraction 0.01 the range stops
  // at 1 and the outlier is counted in the last bin; with 0 the range reaches 100.
  std::vector<double> values(100);
  for (int i = 0; i < 100; ++i) values[i] = (i + 0.5) / 100;
  values.push_back(1);
  values.push_back(100);
  HistogramFigureOptions options;
  options.bins = 10;
  options.tail_fraction = 0.01;
  const std::string svg = distortion_histograms_svg("t", {{"p", "x", values, 0}}, options);
  EXPECT_NE(svg.find("1 above 1: in the end bins"), std::string::npos);
  const auto bars = bars_by_panel(svg);
  std::vector<long> counts;
  for (const Bar& bar : bars.at(0)) counts.push_back(bar.count);
  EXPECT_EQ(counts, (std::vector<long>{10, 10, 10, 10, 10, 10, 10, 10, 10, 12}));
  options.tail_fraction = 0;
  const std::string full = distortion_histograms_svg("t", {{"p", "x", values, 0}}, options);
  EXPECT_EQ(full.find("in the end bins"), std::string::npos);
  EXPECT_EQ(bars_by_panel(full).at(0).back().count, 1);
  EXPECT_EQ(bars_by_panel(full).at(0).front().count, 101);
  options.tail_fraction = 0.5;
  EXPECT_THROW(distortion_histograms_svg("t", {{"p", "x", values, 0}}, options), std::invalid_argument);
}

TEST(SvgHistogram, RejectsEmptyFigures) {
  EXPECT_THROW(distortion_histograms_svg("t", {}), std::invalid_argument);
  EXPECT_THROW(distortion_histograms_svg("t", {{"p", "x", {1.0}, -1}}), std::invalid_argument);
  // A panel with no values, or one value, still draws (a unit range around it).
  EXPECT_TRUE(tags_balance(distortion_histograms_svg("t", {{"p", "x", {}, 0}, {"q", "x", {2.0}, 1}})));
}

// ---------------------------------------------------------------------------------------------
// Morphing

TEST(Morph, FramesGoFromTheSourceToTheBall) {
  const TetMesh source = cube_grid(2, 2, 1);
  // A stand-in ball image: the grid centred, shrunk and twisted a little.
  RowMatrixX3d ball(source.num_vertices(), 3);
  for (int v = 0; v < source.num_vertices(); ++v) {
    const Eigen::RowVector3d p = (source.V.row(v) - Eigen::RowVector3d(1, 1, 0.5)) * 0.5;
    ball.row(v) << p.x() - 0.1 * p.y(), p.y() + 0.1 * p.x(), p.z();
  }
  const auto dir = fresh_dir("morph") / "frames";  // created by the writer
  const int frames = 5;
  const MorphSequence seq = write_morph_sequence(dir.string(), "grid", source, ball, frames);
  ASSERT_EQ(seq.frames.size(), 5u);
  EXPECT_EQ(seq.collection, (dir / "grid.pvd").string());

  // The collection lists the five frames, in order, with timesteps 0 .. 1.
  const std::string pvd = read_text(seq.collection);
  EXPECT_TRUE(tags_balance(pvd));
  expect_python_parses(seq.collection);
  EXPECT_NE(pvd.find("<VTKFile type=\"Collection\""), std::string::npos);
  static const std::regex dataset("<DataSet timestep=\"([^\"]+)\"[^>]* file=\"([^\"]+)\"/>");
  std::vector<std::string> listed;
  std::vector<double> times;
  for (auto it = std::sregex_iterator(pvd.begin(), pvd.end(), dataset); it != std::sregex_iterator(); ++it) {
    times.push_back(std::stod((*it)[1]));
    listed.push_back((*it)[2]);
  }
  ASSERT_EQ(listed.size(), 5u);
  EXPECT_EQ(listed.front(), "grid_0000.vtu");
  EXPECT_EQ(times, (std::vector<double>{0, 0.25, 0.5, 0.75, 1}));

  const double source_volume = total_volume(source);
  for (int k = 0; k < frames; ++k) {
    const std::string path = (dir / listed[k]).string();
    ASSERT_TRUE(std::filesystem::exists(path)) << path;
    EXPECT_EQ(path, seq.frames[k]);
    const MeshFile frame = read_mesh(path);
    EXPECT_EQ(frame.mesh.T, source.T);
    const double t = k / 4.0;
    const RowMatrixX3d expected = (1 - t) * source.V + t * ball;
    EXPECT_LT((frame.mesh.V - expected).cwiseAbs().maxCoeff(), 1e-15) << "frame " << k;
    ASSERT_EQ(frame.cell_data.size(), 1u);
    EXPECT_EQ(frame.cell_data[0].name, "log_volume_ratio");
    // Σ vol(source)·exp(log ratio) is the frame's volume.
    const Eigen::VectorXd ratio = frame.cell_data[0].values.col(0);
    EXPECT_NEAR(ratio.array().exp().matrix().dot(tet_volumes(source)), total_volume(frame.mesh), 1e-12);
    if (k == 0) {
      EXPECT_EQ(ratio.cwiseAbs().maxCoeff(), 0);
    }
  }
  EXPECT_EQ(read_mesh(seq.frames.front()).mesh.V, source.V);
  EXPECT_EQ(read_mesh(seq.frames.back()).mesh.V, ball);
  // Halving the size and the twist (determinant 1.01) scale the volume by 1.01 / 8.
  EXPECT_NEAR(total_volume(read_mesh(seq.frames.back()).mesh), 1.01 * source_volume / 8, 1e-12);
  for (const auto& entry : std::filesystem::directory_iterator(dir))  // no temporaries left
    EXPECT_EQ(entry.path().string().find(".tmp-"), std::string::npos) << entry.path();
}

TEST(Morph, InvertedTetsHaveNaNVolumeRatio) {
  const TetMesh source = cube_grid(1, 1, 1);
  RowMatrixX3d mirror = source.V;
  mirror.col(0) *= -1;
  const auto dir = fresh_dir("morph_mirror");
  const MorphSequence seq = write_morph_sequence(dir.string(), "m", source, mirror, 2);
  const MeshFile last = read_mesh(seq.frames.back());
  EXPECT_TRUE(last.cell_data[0].values.array().isNaN().all());
}

TEST(Morph, RejectsBadArguments) {
  const TetMesh source = cube_grid(1, 1, 1);
  const auto dir = fresh_dir("morph_bad").string();
  EXPECT_THROW(write_morph_sequence(dir, "m", source, source.V, 1), std::invalid_argument);
  EXPECT_THROW(write_morph_sequence(dir, "", source, source.V, 3), std::invalid_argument);
  EXPECT_THROW(write_morph_sequence(dir, "m", source, source.V.topRows(2), 3), std::invalid_argument);
  EXPECT_TRUE(std::filesystem::is_empty(dir));
}
