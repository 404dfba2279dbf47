#pragma once
// Offline figures for reports and experiments: stacked line plots and box plots written as PNG.
// Not for hot loops: drawing allocates freely.

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

namespace tether {

struct PlotSeries {
  std::string label;
  std::vector<double> x, y;
};

struct PlotAxes {
  std::string title, xlabel, ylabel;
  std::vector<PlotSeries> series;
};

/// Line plots, one axes per entry stacked vertically, auto-scaled with ticks, grid and legend, into
/// a PNG. Non-finite samples break a line. Throws std::runtime_error naming the path when it cannot
/// write.
void savePlotPng(const std::string& path, const std::vector<PlotAxes>& axes, int width = 1200,
                 int height_per_axes = 320);

/// Box plots (median, quartiles, whiskers at 1.5 IQR, outliers) per group.
/// Throws std::runtime_error naming the path when it cannot write.
void saveBoxPlotPng(const std::string& path, const std::string& title, const std::string& ylabel,
                    const std::vector<std::pair<std::string, std::vector<double>>>& groups,
                    int width = 900, int height = 500);

/// The pixel rectangle of one axes' data area and the data range it shows: x_min maps to column
/// `left`, x_max to `right`, y_min to row `bottom`, y_max to row `top`.
struct PlotArea {
  int left = 0, top = 0, right = 0, bottom = 0;
  double x_min = 0.0, x_max = 1.0, y_min = 0.0, y_max = 1.0;
  double columnOf(double x) const { return left + (x - x_min) / (x_max - x_min) * (right - left); }
  double rowOf(double y) const { return bottom - (y - y_min) / (y_max - y_min) * (bottom - top); }
};

/// Where savePlotPng draws axes number `index` of `axes` (ranges widened to whole ticks).
PlotArea linePlotArea(const std::vector<PlotAxes>& axes, std::size_t index, int width,
                      int height_per_axes);

/// The statistics a box shows; quartiles by linear interpolation between order statistics (the
/// numpy/R type 7 definition). Whiskers reach the most extreme samples within 1.5 IQR of the box.
struct BoxStats {
  std::size_t count = 0;
  double median = 0.0, q1 = 0.0, q3 = 0.0, whisker_low = 0.0, whisker_high = 0.0;
  std::vector<double> outliers;
};

/// Non-finite samples are ignored; an empty group gives count 0.
BoxStats boxStats(std::vector<double> samples);

/// Where saveBoxPlotPng draws: group i is centred on x = i (x_min = -0.5, x_max = groups - 0.5).
PlotArea boxPlotArea(const std::vector<std::pair<std::string, std::vector<double>>>& groups,
                     int width, int height);

/// Series i of an axes is drawn in plotColorRgb(i % 10) (the tab10 palette); box plots draw their
/// boxes in plotColorRgb(0) and their medians in plotColorRgb(1).
struct Rgb {
  unsigned char r = 0, g = 0, b = 0;
};
Rgb plotColorRgb(std::size_t index);

/// Tick values with a 1-2-5 step covering [lo, hi], about `target` of them; the first tick is
/// <= lo and the last >= hi.
std::vector<double> niceTicks(double lo, double hi, int target = 6);

}  // namespace tether
