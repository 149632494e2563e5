// SPDX-License-Identifier: GPL-3.0-or-later
// SVG histograms of distortion log ratios in the style of the paper's Figs. 14–16: panels in
// rows (volume, angle) and columns (harmonic map, OMT), one x-range and bin set per row.
#pragma once

#include <string>
#include <vector>

namespace ballmap {

// One histogram of a figure.
struct HistogramPanel {
  std::string title;            // e.g. "(a) volume distortion, harmonic map"
  std::string x_label;          // e.g. "log(vol(image) / vol(source))"
  std::vector<double> values;   // non-finite values are left out of the bins and the statistics
  int row = 0;                  // panels of a row share x-range and bins; columns in the given order
};

// Counts of values in `bins` equal bins over [lo, hi] (bin k is [lo + k·w, lo + (k+1)·w), the last
// one closed at hi); values outside [lo, hi] and non-finite ones are not counted.
struct Histogram {
  double lo = 0, hi = 1;
  std::vector<long> counts;
};
// Precondition: lo < hi, bins >= 1 (else std::invalid_argument).
Histogram histogram(const std::vector<double>& values, double lo, double hi, int bins);

struct HistogramFigureOptions {
  int bins = 60;             // bins per panel
  int panel_width = 440;     // pixels, with the axes, ticks and title lines
  int panel_height = 320;
  // A row's x-range leaves out up to this fraction of each panel's values at either end (the
  // far tails of a harmonic map's distortion); they are drawn in the end bins. 0: full range.
  double tail_fraction = 0.001;
};

// The SVG document (UTF-8 text) of the panels laid out by row, each panel titled with its
// title and "n = …, mean = …, std = …"; bars carry data-panel (the panel's index in
// `panels`) and data-count attributes.
// The x-range of a row spans its finite values but the tails (options.tail_fraction), widened
// to whole ticks; values outside it are counted in the end bins (and said so under the title),
// so the bars of a panel add up to its number of finite values. Each panel's y-axis
// runs from 0 to a round number at or above its largest count, so bar heights are
// proportional to counts. Throws std::invalid_argument for empty panels, a negative row or
// bad options.
std::string distortion_histograms_svg(const std::string& title, const std::vector<HistogramPanel>& panels,
                                      const HistogramFigureOptions& options = {});

// Writes distortion_histograms_svg(...) to path atomically (write_atomically).
void write_distortion_histograms_svg(const std::string& path, const std::string& title,
                                     const std::vector<HistogramPanel>& panels,
                                     const HistogramFigureOptions& options = {});

}  // namespace ballmap
