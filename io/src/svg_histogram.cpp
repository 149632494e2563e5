// SPDX-License-Identifier: GPL-3.0-or-later
#include "ballmap/io/svg_histogram.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>

#include "ballmap/core/distortion.h"
#include "ballmap/io/atomic_write.h"
#include "xml_scan.h"

namespace ballmap {

using detail::xml_escaped;

namespace {

// Panel geometry, in pixels: the plot sits inside these margins of its panel.
constexpr double kMarginLeft = 64, kMarginRight = 16, kMarginTop = 64, kMarginBottom = 46;
constexpr double kFigureTitleHeight = 36;
const char* const kBarColors[] = {"#4878b0", "#d8843a", "#5a9e5a", "#a05aa0"};

std::string number(double x, int precision = 4) {
  if (x == 0) x = 0;  // no "-0"
  char text[64];
  std::snprintf(text, sizeof text, "%.*g", precision, x);
  return text;
}

std::string pixels(double x) {
  char text[64];
  std::snprintf(text, sizeof text, "%.3f", x);
  return text;
}

std::vector<double> finite_values(const std::vector<double>& values) {
  std::vector<double> finite;
  finite.reserve(values.size());
  for (double v : values)
    if (std::isfinite(v)) finite.push_back(v);
  return finite;
}

// 1, 2 or 5 times a power of ten, about span / ticks.
double round_step(double span, int ticks) {
  const double raw = span / ticks;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  const double scaled = raw / magnitude;
  return (scaled <= 1 ? 1 : scaled <= 2 ? 2 : scaled <= 5 ? 5 : 10) * magnitude;
}

// An axis from lo to hi with ticks at whole multiples of step, lo and hi among them.
struct Axis {
  double lo = 0, hi = 1, step = 1;
};

// The x-axis of a row: from the lowest to the highest of its panels' tail quantiles (order
// statistics at tail·(n-1) and (1-tail)·(n-1) of the finite values), widened to whole ticks.
Axis row_axis(const std::vector<const HistogramPanel*>& row, double tail) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const HistogramPanel* panel : row) {
    std::vector<double> sorted = finite_values(panel->values);
    if (sorted.empty()) continue;
    std::sort(sorted.begin(), sorted.end());
    const double last = static_cast<double>(sorted.size() - 1);
    lo = std::min(lo, sorted[static_cast<size_t>(std::floor(tail * last))]);
    hi = std::max(hi, sorted[static_cast<size_t>(std::ceil((1 - tail) * last))]);
  }
  if (lo > hi) lo = -1, hi = 1;            // no finite values at all
  if (lo == hi) lo -= 0.5, hi += 0.5;      // one distinct value
  Axis axis;
  axis.step = round_step(hi - lo, 6);
  axis.lo = std::floor(lo / axis.step) * axis.step;
  axis.hi = std::ceil(hi / axis.step) * axis.step;
  return axis;
}

// The y-axis of a panel: 0 to a round count at or above the largest one, whole-count ticks.
Axis count_axis(long largest) {
  Axis axis;
  axis.lo = 0;
  axis.step = largest > 0 ? std::max(1.0, round_step(static_cast<double>(largest), 4)) : 1;
  axis.hi = std::max(1.0, std::ceil(largest / axis.step) * axis.step);
  return axis;
}

std::vector<double> tick_values(const Axis& axis) {
  std::vector<double> ticks;
  const long first = std::lround(axis.lo / axis.step), last = std::lround(axis.hi / axis.step);
  for (long k = first; k <= last; ++k) ticks.push_back(k * axis.step);
  return ticks;
}

void check_options(const std::vector<HistogramPanel>& panels, const HistogramFigureOptions& options) {
  if (panels.empty()) throw std::invalid_argument("distortion_histograms_svg: no panels");
  if (options.bins < 1) throw std::invalid_argument("distortion_histograms_svg: bins must be at least 1");
  if (options.panel_width < 200 || options.panel_height < 160)
    throw std::invalid_argument("distortion_histograms_svg: panels need at least 200 by 160 pixels");
  if (!(options.tail_fraction >= 0 && options.tail_fraction < 0.5))
    throw std::invalid_argument("distortion_histograms_svg: tail_fraction must be in [0, 0.5)");
  for (const HistogramPanel& panel : panels)
    if (panel.row < 0)
      throw std::invalid_argument("distortion_histograms_svg: panel \"" + panel.title + "\" has negative row " +
                                  std::to_string(panel.row));
}

// "n = 1200, mean = -0.012, std = 0.34" (and how many non-finite values were left out).
std::string statistics_line(const HistogramPanel& panel, const std::vector<double>& finite) {
  const DistributionStats s = describe(finite);
  std::string line = "n = " + std::to_string(s.count) + ", mean = " + number(s.mean) + ", std = " + number(s.std);
  const size_t left_out = panel.values.size() - finite.size();
  if (left_out > 0) line += " (" + std::to_string(left_out) + " non-finite left out)";
  return line;
}

// The values clamped into [lo, hi], and how many were below and above.
struct ClampedValues {
  std::vector<double> values;
  long below = 0, above = 0;
};
ClampedValues clamped(const std::vector<double>& values, const Axis& axis) {
  ClampedValues c;
  c.values.reserve(values.size());
  for (double v : values) {
    c.below += v < axis.lo;
    c.above += v > axis.hi;
    c.values.push_back(std::clamp(v, axis.lo, axis.hi));
  }
  return c;
}

// "3 below -2, 1 above 4: in the end bins", or empty when the range holds every value.
std::string tails_line(const ClampedValues& c, const Axis& axis) {
  std::string line;
  if (c.below > 0) line += std::to_string(c.below) + " below " + number(axis.lo);
  if (c.above > 0) line += (line.empty() ? "" : ", ") + std::to_string(c.above) + " above " + number(axis.hi);
  return line.empty() ? line : line + ": in the end bins";
}

// One panel at (x, y): title lines, bars, axes with ticks and labels, a dashed line at 0.
void write_panel(std::ostream& out, const HistogramPanel& panel, int index, int column, const Axis& x_axis,
                 double x, double y, const HistogramFigureOptions& options) {
  const std::vector<double> finite = finite_values(panel.values);
  const ClampedValues in_range = clamped(finite, x_axis);
  const Histogram h = histogram(in_range.values, x_axis.lo, x_axis.hi, options.bins);
  const Axis y_axis = count_axis(*std::max_element(h.counts.begin(), h.counts.end()));
  const double width = options.panel_width - kMarginLeft - kMarginRight;
  const double height = options.panel_height - kMarginTop - kMarginBottom;
  const double bottom = kMarginTop + height;
  auto x_pixel = [&](double v) { return kMarginLeft + (v - x_axis.lo) / (x_axis.hi - x_axis.lo) * width; };
  auto y_pixel = [&](double count) { return bottom - count / y_axis.hi * height; };
  const double center = kMarginLeft + width / 2;

  out << "<g class=\"panel\" data-panel=\"" << index << "\" transform=\"translate(" << pixels(x) << ","
      << pixels(y) << ")\">\n";
  out << "<text x=\"" << pixels(center) << "\" y=\"20\" text-anchor=\"middle\" font-size=\"13\" "
      << "font-weight=\"bold\">" << xml_escaped(panel.title) << "</text>\n";
  out << "<text x=\"" << pixels(center) << "\" y=\"38\" text-anchor=\"middle\" font-size=\"11\">"
      << xml_escaped(statistics_line(panel, finite)) << "</text>\n";
  const std::string tails = tails_line(in_range, x_axis);
  if (!tails.empty())
    out << "<text x=\"" << pixels(center) << "\" y=\"53\" text-anchor=\"middle\" font-size=\"10\">" << tails
        << "</text>\n";

  const double bar_width = width / options.bins;
  const char* color = kBarColors[column % 4];
  for (int k = 0; k < options.bins; ++k) {
    const double top = y_pixel(static_cast<double>(h.counts[k]));
    out << "<rect class=\"bar\" data-panel=\"" << index << "\" data-count=\"" << h.counts[k] << "\" x=\""
        << pixels(kMarginLeft + k * bar_width) << "\" y=\"" << pixels(top) << "\" width=\"" << pixels(bar_width)
        << "\" height=\"" << pixels(bottom - top) << "\" fill=\"" << color << "\"/>\n";
  }
  if (x_axis.lo < 0 && x_axis.hi > 0)
    out << "<line x1=\"" << pixels(x_pixel(0)) << "\" y1=\"" << pixels(kMarginTop) << "\" x2=\""
        << pixels(x_pixel(0)) << "\" y2=\"" << pixels(bottom)
        << "\" stroke=\"#b03030\" stroke-width=\"1\" stroke-dasharray=\"4 3\"/>\n";

  out << "<g stroke=\"black\" stroke-width=\"1\">\n";
  out << "<line x1=\"" << pixels(kMarginLeft) << "\" y1=\"" << pixels(bottom) << "\" x2=\""
      << pixels(kMarginLeft + width) << "\" y2=\"" << pixels(bottom) << "\"/>\n";
  out << "<line x1=\"" << pixels(kMarginLeft) << "\" y1=\"" << pixels(kMarginTop) << "\" x2=\""
      << pixels(kMarginLeft) << "\" y2=\"" << pixels(bottom) << "\"/>\n";
  for (double v : tick_values(x_axis))
    out << "<line x1=\"" << pixels(x_pixel(v)) << "\" y1=\"" << pixels(bottom) << "\" x2=\"" << pixels(x_pixel(v))
        << "\" y2=\"" << pixels(bottom + 5) << "\"/>\n";
  for (double v : tick_values(y_axis))
    out << "<line x1=\"" << pixels(kMarginLeft - 5) << "\" y1=\"" << pixels(y_pixel(v)) << "\" x2=\""
        << pixels(kMarginLeft) << "\" y2=\"" << pixels(y_pixel(v)) << "\"/>\n";
  out << "</g>\n";

  out << "<g font-size=\"10\">\n";
  for (double v : tick_values(x_axis))
    out << "<text x=\"" << pixels(x_pixel(v)) << "\" y=\"" << pixels(bottom + 17)
        << "\" text-anchor=\"middle\">" << number(v) << "</text>\n";
  for (double v : tick_values(y_axis))
    out << "<text x=\"" << pixels(kMarginLeft - 8) << "\" y=\"" << pixels(y_pixel(v) + 3.5)
        << "\" text-anchor=\"end\">" << number(v, 10) << "</text>\n";
  out << "</g>\n";
  out << "<text x=\"" << pixels(center) << "\" y=\"" << pixels(bottom + 36) << "\" text-anchor=\"middle\">"
      << xml_escaped(panel.x_label) << "</text>\n";
  out << "<text transform=\"translate(14," << pixels(kMarginTop + height / 2)
      << ") rotate(-90)\" text-anchor=\"middle\">count</text>\n";
  out << "</g>\n";
}

}  // namespace

Histogram histogram(const std::vector<double>& values, double lo, double hi, int bins) {
  if (!(lo < hi) || bins < 1)
    throw std::invalid_argument("histogram: needs lo < hi and at least one bin (got [" + number(lo) + ", " +
                                number(hi) + "], " + std::to_string(bins) + " bins)");
  Histogram h;
  h.lo = lo;
  h.hi = hi;
  h.counts.assign(bins, 0);
  const double bin_width = (hi - lo) / bins;
  for (double v : values) {
    if (!(v >= lo && v <= hi)) continue;  // also drops NaN
    const long k = std::min<long>(static_cast<long>((v - lo) / bin_width), bins - 1);
    ++h.counts[k];
  }
  return h;
}

std::string distortion_histograms_svg(const std::string& title, const std::vector<HistogramPanel>& panels,
                                      const HistogramFigureOptions& options) {
  check_options(panels, options);
  std::map<int, std::vector<const HistogramPanel*>> rows;  // by row number, panels in the given order
  for (const HistogramPanel& panel : panels) rows[panel.row].push_back(&panel);
  size_t columns = 0;
  for (const auto& [row, members] : rows) columns = std::max(columns, members.size());
  const double width = static_cast<double>(columns) * options.panel_width;
  const double height = kFigureTitleHeight + static_cast<double>(rows.size()) * options.panel_height;

  std::ostringstream out;
  out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << pixels(width) << "\" height=\"" << pixels(height)
      << "\" viewBox=\"0 0 " << pixels(width) << " " << pixels(height)
      << "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  out << "<rect x=\"0\" y=\"0\" width=\"" << pixels(width) << "\" height=\"" << pixels(height)
      << "\" fill=\"white\"/>\n";
  out << "<text x=\"" << pixels(width / 2) << "\" y=\"24\" text-anchor=\"middle\" font-size=\"16\" "
      << "font-weight=\"bold\">" << xml_escaped(title) << "</text>\n";
  int row_rank = 0;
  for (const auto& [row, members] : rows) {
    const Axis x_axis = row_axis(members, options.tail_fraction);
    for (size_t column = 0; column < members.size(); ++column) {
      const int index = static_cast<int>(members[column] - panels.data());
      write_panel(out, *members[column], index, static_cast<int>(column), x_axis,
                  static_cast<double>(column) * options.panel_width,
                  kFigureTitleHeight + static_cast<double>(row_rank) * options.panel_height, options);
    }
    ++row_rank;
  }
  out << "</svg>\n";
  return out.str();
}

void write_distortion_histograms_svg(const std::string& path, const std::string& title,
                                     const std::vector<HistogramPanel>& panels,
                                     const HistogramFigureOptions& options) {
  const std::string svg = distortion_histograms_svg(title, panels, options);
  write_atomically(path, [&](std::ostream& out) { out << svg; });
}

}  // namespace ballmap
