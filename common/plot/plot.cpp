#include "common/plot/plot.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace tether {
namespace {

constexpr int kLineMarginLeft = 84;
constexpr int kLineMarginRight = 24;
constexpr int kLineMarginTop = 34;
constexpr int kLineMarginBottom = 50;
constexpr int kBoxMarginBottom = 58;
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kFontScale = 0.45;
constexpr double kTitleScale = 0.55;
constexpr int kSubpixelShift = 4;  // cv drawing with 1/16 pixel coordinates
const cv::Scalar kWhite(255, 255, 255);
const cv::Scalar kBlack(0, 0, 0);
const cv::Scalar kGrid(225, 225, 225);
const cv::Scalar kText(40, 40, 40);

constexpr std::array<Rgb, 10> kPalette{{{31, 119, 180},
                                        {255, 127, 14},
                                        {44, 160, 44},
                                        {214, 39, 40},
                                        {148, 103, 189},
                                        {140, 86, 75},
                                        {227, 119, 194},
                                        {127, 127, 127},
                                        {188, 189, 34},
                                        {23, 190, 207}}};

cv::Scalar bgr(Rgb c) {
  return cv::Scalar(c.b, c.g, c.r);
}

cv::Point subpixel(double column, double row) {
  constexpr double scale = 1 << kSubpixelShift;
  return cv::Point(static_cast<int>(std::lround(column * scale)),
                   static_cast<int>(std::lround(row * scale)));
}

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    if (std::isfinite(v)) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
  bool empty() const { return !(lo <= hi); }
};

std::vector<double> rangeTicks(Range r) {
  if (r.empty()) return {0.0, 1.0};
  return niceTicks(r.lo, r.hi);
}

std::string tickLabel(double value, double step) {
  char buf[32];
  const double magnitude = std::max(std::abs(value), step);
  if (magnitude >= 1e6 || step < 1e-4) {
    std::snprintf(buf, sizeof buf, "%.3g", value);
  } else {
    const int decimals = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
    std::snprintf(buf, sizeof buf, "%.*f", decimals, value);
  }
  return buf;
}

cv::Size textSize(const std::string& text, double scale, int* baseline = nullptr) {
  int base = 0;
  const cv::Size size = cv::getTextSize(text, kFont, scale, 1, &base);
  if (baseline) *baseline = base;
  return size;
}

/// Draws text with its anchor at (x, y): halign -1 left, 0 centre, 1 right; y is the baseline.
void drawText(cv::Mat& img, const std::string& text, int x, int y, int halign, double scale,
              const cv::Scalar& color = kText) {
  if (text.empty()) return;
  const cv::Size size = textSize(text, scale);
  const int x0 = halign < 0 ? x : (halign == 0 ? x - size.width / 2 : x - size.width);
  cv::putText(img, text, cv::Point(x0, y), kFont, scale, color, 1, cv::LINE_AA);
}

/// Vertical text reading bottom to top, centred on (x_centre, y_centre).
void drawVerticalText(cv::Mat& img, const std::string& text, int x_centre, int y_centre) {
  if (text.empty()) return;
  int baseline = 0;
  const cv::Size size = textSize(text, kFontScale, &baseline);
  cv::Mat horizontal(size.height + baseline + 4, size.width + 4, img.type(), kWhite);
  cv::putText(horizontal, text, cv::Point(2, size.height + 2), kFont, kFontScale, kText, 1,
              cv::LINE_AA);
  cv::Mat vertical;
  cv::rotate(horizontal, vertical, cv::ROTATE_90_COUNTERCLOCKWISE);
  cv::Rect target(x_centre - vertical.cols / 2, y_centre - vertical.rows / 2, vertical.cols,
                  vertical.rows);
  const cv::Rect clipped = target & cv::Rect(0, 0, img.cols, img.rows);
  if (clipped.empty()) return;
  vertical(cv::Rect(clipped.x - target.x, clipped.y - target.y, clipped.width, clipped.height))
      .copyTo(img(clipped));
}

/// Grid, frame and tick labels of an area; x ticks only when given.
void drawFrame(cv::Mat& img, const PlotArea& area, const std::vector<double>& x_ticks,
               const std::vector<double>& y_ticks) {
  const double y_step = y_ticks.size() > 1 ? y_ticks[1] - y_ticks[0] : 1.0;
  for (double y : y_ticks) {
    const int row = static_cast<int>(std::lround(area.rowOf(y)));
    cv::line(img, {area.left, row}, {area.right, row}, kGrid, 1);
    drawText(img, tickLabel(y, y_step), area.left - 6, row + 5, 1, kFontScale);
  }
  const double x_step = x_ticks.size() > 1 ? x_ticks[1] - x_ticks[0] : 1.0;
  for (double x : x_ticks) {
    const int column = static_cast<int>(std::lround(area.columnOf(x)));
    cv::line(img, {column, area.top}, {column, area.bottom}, kGrid, 1);
    drawText(img, tickLabel(x, x_step), column, area.bottom + 18, 0, kFontScale);
  }
  cv::rectangle(img, {area.left, area.top}, {area.right, area.bottom}, kBlack, 1);
}

void writePng(const std::string& path, const cv::Mat& img, const char* who) {
  bool written = false;
  try {
    written = cv::imwrite(path, img);
  } catch (const cv::Exception& e) {
    throw std::runtime_error(std::string(who) + ": cannot write " + path + ": " + e.what());
  }
  if (!written) {
    throw std::runtime_error(std::string(who) + ": cannot write " + path +
                             " (does its folder exist and is it writable?)");
  }
}

void checkSize(const char* who, const std::string& path, int width, int height) {
  if (width < 200 || height < 150) {
    throw std::invalid_argument(std::string(who) + ": " + path + ": image " +
                                std::to_string(width) + "x" + std::to_string(height) +
                                " is too small (at least 200x150)");
  }
}

void drawLegend(cv::Mat& img, const PlotArea& area, const std::vector<PlotSeries>& series) {
  int widest = 0;
  int entries = 0;
  for (const PlotSeries& s : series) {
    if (s.label.empty()) continue;
    widest = std::max(widest, textSize(s.label, kFontScale).width);
    ++entries;
  }
  if (entries == 0) return;
  constexpr int kRow = 18;
  constexpr int kSwatch = 22;
  const int box_w = widest + kSwatch + 18;
  const int box_h = entries * kRow + 8;
  const int x0 = area.right - box_w - 8;
  const int y0 = area.top + 8;
  cv::rectangle(img, {x0, y0}, {x0 + box_w, y0 + box_h}, kWhite, cv::FILLED);
  cv::rectangle(img, {x0, y0}, {x0 + box_w, y0 + box_h}, cv::Scalar(160, 160, 160), 1);
  int row = y0 + 4 + kRow / 2;
  for (std::size_t i = 0; i < series.size(); ++i) {
    if (series[i].label.empty()) continue;
    cv::line(img, {x0 + 6, row}, {x0 + 6 + kSwatch, row}, bgr(plotColorRgb(i)), 2, cv::LINE_AA);
    drawText(img, series[i].label, x0 + kSwatch + 12, row + 5, -1, kFontScale);
    row += kRow;
  }
}

void drawSeries(cv::Mat& img, const PlotArea& area, const PlotSeries& s, const cv::Scalar& color) {
  const std::size_t n = std::min(s.x.size(), s.y.size());
  std::vector<cv::Point> run;
  auto flush = [&] {
    if (run.size() == 1) {
      cv::circle(img, run.front(), 2 << kSubpixelShift, color, cv::FILLED, cv::LINE_AA,
                 kSubpixelShift);
    } else if (run.size() > 1) {
      cv::polylines(img, run, false, color, 2, cv::LINE_AA, kSubpixelShift);
    }
    run.clear();
  };
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) {
      flush();
      continue;
    }
    run.push_back(subpixel(area.columnOf(s.x[i]), area.rowOf(s.y[i])));
  }
  flush();
}

struct AxesTicks {
  std::vector<double> x, y;
};

AxesTicks axesTicks(const PlotAxes& axes) {
  Range x, y;
  for (const PlotSeries& s : axes.series) {
    const std::size_t n = std::min(s.x.size(), s.y.size());
    for (std::size_t i = 0; i < n; ++i) {
      if (std::isfinite(s.x[i]) && std::isfinite(s.y[i])) {
        x.add(s.x[i]);
        y.add(s.y[i]);
      }
    }
  }
  return {rangeTicks(x), rangeTicks(y)};
}

PlotArea areaFromTicks(int left, int top, int right, int bottom, const std::vector<double>& x,
                       const std::vector<double>& y) {
  PlotArea area;
  area.left = left;
  area.top = top;
  area.right = right;
  area.bottom = bottom;
  area.x_min = x.front();
  area.x_max = x.back();
  area.y_min = y.front();
  area.y_max = y.back();
  return area;
}

}  // namespace

Rgb plotColorRgb(std::size_t index) {
  return kPalette[index % kPalette.size()];
}

std::vector<double> niceTicks(double lo, double hi, int target) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) return {0.0, 1.0};
  if (lo > hi) std::swap(lo, hi);
  if (hi - lo <= 1e-12 * std::max(1.0, std::abs(lo))) {
    const double pad = lo == 0.0 ? 1.0 : 0.1 * std::abs(lo);
    lo -= pad;
    hi += pad;
  }
  target = std::max(target, 2);
  const double raw = (hi - lo) / (target - 1);
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  const double fraction = raw / magnitude;
  const double nice = fraction <= 1.0 ? 1.0 : fraction <= 2.0 ? 2.0 : fraction <= 5.0 ? 5.0 : 10.0;
  const double step = nice * magnitude;
  const double first = std::floor(lo / step + 1e-9) * step;
  const double last = std::ceil(hi / step - 1e-9) * step;
  const int count = static_cast<int>(std::lround((last - first) / step)) + 1;
  std::vector<double> ticks;
  ticks.reserve(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) {
    double t = first + i * step;
    if (std::abs(t) < 1e-9 * step) t = 0.0;
    ticks.push_back(t);
  }
  return ticks;
}

PlotArea linePlotArea(const std::vector<PlotAxes>& axes, std::size_t index, int width,
                      int height_per_axes) {
  const AxesTicks ticks = axesTicks(axes.at(index));
  const int top = static_cast<int>(index) * height_per_axes;
  return areaFromTicks(kLineMarginLeft, top + kLineMarginTop, width - kLineMarginRight,
                       top + height_per_axes - kLineMarginBottom, ticks.x, ticks.y);
}

void savePlotPng(const std::string& path, const std::vector<PlotAxes>& axes, int width,
                 int height_per_axes) {
  checkSize("savePlotPng", path, width, height_per_axes);
  if (axes.empty()) throw std::invalid_argument("savePlotPng: " + path + ": no axes to plot");
  cv::Mat img(height_per_axes * static_cast<int>(axes.size()), width, CV_8UC3, kWhite);
  for (std::size_t a = 0; a < axes.size(); ++a) {
    const AxesTicks ticks = axesTicks(axes[a]);
    const PlotArea area = linePlotArea(axes, a, width, height_per_axes);
    drawFrame(img, area, ticks.x, ticks.y);
    for (std::size_t s = 0; s < axes[a].series.size(); ++s) {
      drawSeries(img, area, axes[a].series[s], bgr(plotColorRgb(s)));
    }
    drawLegend(img, area, axes[a].series);
    drawText(img, axes[a].title, (area.left + area.right) / 2, area.top - 10, 0, kTitleScale);
    drawText(img, axes[a].xlabel, (area.left + area.right) / 2, area.bottom + 40, 0, kFontScale);
    drawVerticalText(img, axes[a].ylabel, 14, (area.top + area.bottom) / 2);
  }
  writePng(path, img, "savePlotPng");
}

BoxStats boxStats(std::vector<double> samples) {
  std::erase_if(samples, [](double v) { return !std::isfinite(v); });
  BoxStats stats;
  stats.count = samples.size();
  if (samples.empty()) return stats;
  std::sort(samples.begin(), samples.end());
  auto quantile = [&](double p) {
    const double h = p * static_cast<double>(samples.size() - 1);
    const std::size_t i = static_cast<std::size_t>(std::floor(h));
    const std::size_t j = std::min(i + 1, samples.size() - 1);
    return samples[i] + (h - static_cast<double>(i)) * (samples[j] - samples[i]);
  };
  stats.q1 = quantile(0.25);
  stats.median = quantile(0.5);
  stats.q3 = quantile(0.75);
  const double iqr = stats.q3 - stats.q1;
  const double fence_low = stats.q1 - 1.5 * iqr;
  const double fence_high = stats.q3 + 1.5 * iqr;
  stats.whisker_low = stats.q1;
  stats.whisker_high = stats.q3;
  for (double v : samples) {
    if (v < fence_low || v > fence_high) {
      stats.outliers.push_back(v);
    } else {
      stats.whisker_low = std::min(stats.whisker_low, v);
      stats.whisker_high = std::max(stats.whisker_high, v);
    }
  }
  return stats;
}

PlotArea boxPlotArea(const std::vector<std::pair<std::string, std::vector<double>>>& groups,
                     int width, int height) {
  Range y;
  for (const auto& group : groups) {
    for (double v : group.second) y.add(v);
  }
  const std::vector<double> y_ticks = rangeTicks(y);
  const double n = static_cast<double>(std::max<std::size_t>(groups.size(), 1));
  return areaFromTicks(kLineMarginLeft, kLineMarginTop, width - kLineMarginRight,
                       height - kBoxMarginBottom, {-0.5, n - 0.5}, y_ticks);
}

void saveBoxPlotPng(const std::string& path, const std::string& title, const std::string& ylabel,
                    const std::vector<std::pair<std::string, std::vector<double>>>& groups,
                    int width, int height) {
  checkSize("saveBoxPlotPng", path, width, height);
  cv::Mat img(height, width, CV_8UC3, kWhite);
  const PlotArea area = boxPlotArea(groups, width, height);
  Range y;
  for (const auto& group : groups) {
    for (double v : group.second) y.add(v);
  }
  drawFrame(img, area, {}, rangeTicks(y));
  const double half_box = 0.25 * (area.columnOf(1.0) - area.columnOf(0.0));
  const cv::Scalar box_fill(235, 215, 195);
  const cv::Scalar box_edge = bgr(plotColorRgb(0));
  const cv::Scalar median_color = bgr(plotColorRgb(1));
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const double centre = area.columnOf(static_cast<double>(g));
    const int label_x = static_cast<int>(std::lround(centre));
    drawText(img, groups[g].first, label_x, area.bottom + 20, 0, kFontScale);
    const BoxStats stats = boxStats(groups[g].second);
    if (stats.count == 0) {
      drawText(img, "(no data)", label_x, (area.top + area.bottom) / 2, 0, kFontScale);
      continue;
    }
    drawText(img, "n=" + std::to_string(stats.count), label_x, area.bottom + 40, 0, 0.38);
    const cv::Point box_a = subpixel(centre - half_box, area.rowOf(stats.q3));
    const cv::Point box_b = subpixel(centre + half_box, area.rowOf(stats.q1));
    cv::rectangle(img, box_a, box_b, box_fill, cv::FILLED, cv::LINE_AA, kSubpixelShift);
    cv::rectangle(img, box_a, box_b, box_edge, 1, cv::LINE_AA, kSubpixelShift);
    const double cap = 0.5 * half_box;
    for (const auto& [from, to] :
         {std::pair{stats.q3, stats.whisker_high}, std::pair{stats.q1, stats.whisker_low}}) {
      cv::line(img, subpixel(centre, area.rowOf(from)), subpixel(centre, area.rowOf(to)), kBlack, 1,
               cv::LINE_AA, kSubpixelShift);
      cv::line(img, subpixel(centre - cap, area.rowOf(to)), subpixel(centre + cap, area.rowOf(to)),
               kBlack, 1, cv::LINE_AA, kSubpixelShift);
    }
    cv::line(img, subpixel(centre - half_box, area.rowOf(stats.median)),
             subpixel(centre + half_box, area.rowOf(stats.median)), median_color, 2, cv::LINE_AA,
             kSubpixelShift);
    for (double v : stats.outliers) {
      cv::circle(img, subpixel(centre, area.rowOf(v)), 3 << kSubpixelShift, kBlack, 1, cv::LINE_AA,
                 kSubpixelShift);
    }
  }
  drawText(img, title, (area.left + area.right) / 2, area.top - 12, 0, kTitleScale);
  drawVerticalText(img, ylabel, 14, (area.top + area.bottom) / 2);
  writePng(path, img, "saveBoxPlotPng");
}

}  // namespace tether
