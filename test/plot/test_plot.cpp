#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>
#include <string>

#include "common/plot/plot.hpp"

namespace tether {
namespace {

std::filesystem::path tempPng(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / "tether_test_plot";
  std::filesystem::create_directories(dir);
  return dir / name;
}

/// Distance of a BGR pixel to an RGB colour (sum of absolute channel differences).
int colorDistance(const cv::Vec3b& pixel, Rgb c) {
  return std::abs(pixel[0] - c.b) + std::abs(pixel[1] - c.g) + std::abs(pixel[2] - c.r);
}

/// The centre of the stroke of colour c in column `column`, searched within [top, bottom]: the
/// closest-coloured pixel and its contiguous neighbours of that colour, weighted by closeness (an
/// antialiased line of width 2 covers two or three rows).
double strokeRow(const cv::Mat& img, int column, int top, int bottom, Rgb c) {
  constexpr int kFar = 200;
  int best_row = -1;
  int best = 1 << 30;
  for (int row = top; row <= bottom; ++row) {
    const int d = colorDistance(img.at<cv::Vec3b>(row, column), c);
    if (d < best) {
      best = d;
      best_row = row;
    }
  }
  EXPECT_LT(best, 40) << "no pixel of the colour in column " << column;
  double weight_sum = 0.0;
  double row_sum = 0.0;
  for (int step : {-1, 1}) {
    for (int row = step < 0 ? best_row : best_row + 1; row >= top && row <= bottom; row += step) {
      const int d = colorDistance(img.at<cv::Vec3b>(row, column), c);
      if (d >= kFar) break;
      weight_sum += kFar - d;
      row_sum += (kFar - d) * static_cast<double>(row);
    }
  }
  return row_sum / weight_sum;
}

TEST(NiceTicks, OneTwoFiveStepsCoveringTheRange) {
  const std::vector<double> ticks = niceTicks(0.13, 9.7, 6);
  ASSERT_EQ(ticks.size(), 6u);
  for (std::size_t i = 0; i < ticks.size(); ++i) EXPECT_NEAR(ticks[i], 2.0 * i, 1e-12);

  const std::vector<double> small = niceTicks(-0.0123, 0.0371, 6);
  ASSERT_GE(small.size(), 2u);
  EXPECT_NEAR(small[1] - small[0], 0.01, 1e-15);
  EXPECT_NEAR(small.front(), -0.02, 1e-15);
  EXPECT_NEAR(small.back(), 0.04, 1e-15);

  const std::vector<double> flat = niceTicks(3.0, 3.0);
  EXPECT_LT(flat.front(), 3.0);
  EXPECT_GT(flat.back(), 3.0);
}

TEST(LinePlot, AKnownPointIsDrawnWhereTheAxesMappingSays) {
  // Axes 0: a horizontal line at y = 3 over x in [0, 10] and a second series that spans y in
  // [0, 10], so the ticks are 0..10 on both axes. Axes 1: a line y = -x over [0, 100].
  PlotAxes first{"first", "t [s]", "y [m]", {}};
  first.series.push_back({"flat", {0.0, 10.0}, {3.0, 3.0}});
  first.series.push_back({"", {0.0, 10.0}, {0.0, 10.0}});
  PlotAxes second{"second", "x", "y", {}};
  second.series.push_back({"", {}, {}});
  for (int i = 0; i <= 100; ++i) {
    second.series[0].x.push_back(i);
    second.series[0].y.push_back(-i);
  }
  const std::vector<PlotAxes> axes{first, second};
  constexpr int kWidth = 800;
  constexpr int kHeight = 300;
  const auto path = tempPng("line.png");
  savePlotPng(path.string(), axes, kWidth, kHeight);

  const cv::Mat img = cv::imread(path.string(), cv::IMREAD_COLOR);
  ASSERT_EQ(img.cols, kWidth);
  ASSERT_EQ(img.rows, 2 * kHeight);

  const PlotArea a0 = linePlotArea(axes, 0, kWidth, kHeight);
  EXPECT_DOUBLE_EQ(a0.x_min, 0.0);
  EXPECT_DOUBLE_EQ(a0.x_max, 10.0);
  EXPECT_DOUBLE_EQ(a0.y_min, 0.0);
  EXPECT_DOUBLE_EQ(a0.y_max, 10.0);
  EXPECT_DOUBLE_EQ(a0.columnOf(0.0), a0.left);
  EXPECT_DOUBLE_EQ(a0.rowOf(10.0), a0.top);
  // The flat line at y = 3, sampled at x = 2 (left of the legend): 30 % up from the bottom.
  const int column = static_cast<int>(std::lround(a0.columnOf(2.0)));
  const double expected_row = a0.bottom - 0.3 * (a0.bottom - a0.top);
  EXPECT_NEAR(strokeRow(img, column, a0.top + 1, a0.bottom - 1, plotColorRgb(0)), expected_row,
              1.0);
  // The diagonal (second colour) passes x = 4 at y = 4.
  const int diag_column = static_cast<int>(std::lround(a0.columnOf(4.0)));
  EXPECT_NEAR(strokeRow(img, diag_column, a0.top + 1, a0.bottom - 1, plotColorRgb(1)),
              a0.rowOf(4.0), 1.0);

  // The second axes lies below the first and maps y = -25 a quarter down from its top.
  const PlotArea a1 = linePlotArea(axes, 1, kWidth, kHeight);
  EXPECT_GE(a1.top, kHeight);
  EXPECT_DOUBLE_EQ(a1.y_min, -100.0);
  EXPECT_DOUBLE_EQ(a1.y_max, 0.0);
  const int c1 = static_cast<int>(std::lround(a1.columnOf(25.0)));
  EXPECT_NEAR(strokeRow(img, c1, a1.top + 1, a1.bottom - 1, plotColorRgb(0)),
              a1.top + 0.25 * (a1.bottom - a1.top), 1.0);
}

TEST(BoxStats, QuartilesWhiskersAndOutliersOfAKnownSample) {
  // 1..9 and 100: type-7 quartiles at h = 2.25, 4.5, 6.75 -> 3.25, 5.5, 7.75; IQR 4.5, fences
  // -3.5 and 14.5, so 100 is the only outlier and the whiskers reach 1 and 9.
  const BoxStats s = boxStats({9, 100, 1, 2, 3, 4, 5, 6, 7, 8, NAN});
  EXPECT_EQ(s.count, 10u);
  EXPECT_DOUBLE_EQ(s.q1, 3.25);
  EXPECT_DOUBLE_EQ(s.median, 5.5);
  EXPECT_DOUBLE_EQ(s.q3, 7.75);
  EXPECT_DOUBLE_EQ(s.whisker_low, 1.0);
  EXPECT_DOUBLE_EQ(s.whisker_high, 9.0);
  ASSERT_EQ(s.outliers.size(), 1u);
  EXPECT_DOUBLE_EQ(s.outliers[0], 100.0);
  EXPECT_EQ(boxStats({}).count, 0u);
}

TEST(BoxPlot, TheMedianLineLandsAtTheRightRow) {
  const std::vector<std::pair<std::string, std::vector<double>>> groups{
      {"a", {1, 2, 3, 4, 5, 6, 7, 8, 9, 20}}, {"b", {10, 12, 14, 16, 18}}, {"empty", {}}};
  constexpr int kWidth = 600;
  constexpr int kHeight = 400;
  const auto path = tempPng("box.png");
  saveBoxPlotPng(path.string(), "boxes", "error [m]", groups, kWidth, kHeight);
  const cv::Mat img = cv::imread(path.string(), cv::IMREAD_COLOR);
  ASSERT_EQ(img.cols, kWidth);
  ASSERT_EQ(img.rows, kHeight);

  const PlotArea area = boxPlotArea(groups, kWidth, kHeight);
  EXPECT_DOUBLE_EQ(area.y_min, 0.0);
  EXPECT_DOUBLE_EQ(area.y_max, 20.0);
  // Medians 5.5 and 14 at each box's centre column.
  const int col_a = static_cast<int>(std::lround(area.columnOf(0.0)));
  const int col_b = static_cast<int>(std::lround(area.columnOf(1.0)));
  EXPECT_NEAR(strokeRow(img, col_a, area.top, area.bottom, plotColorRgb(1)),
              area.bottom - 5.5 / 20.0 * (area.bottom - area.top), 1.0);
  EXPECT_NEAR(strokeRow(img, col_b, area.top, area.bottom, plotColorRgb(1)),
              area.bottom - 14.0 / 20.0 * (area.bottom - area.top), 1.0);
}

TEST(PlotFiles, AnUnwritablePathThrowsNamingIt) {
  const std::string path = "/nonexistent_tether_dir/sub/plot.png";
  const std::vector<PlotAxes> axes{{"t", "x", "y", {{"s", {0, 1}, {0, 1}}}}};
  try {
    savePlotPng(path, axes);
    FAIL() << "savePlotPng did not throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  try {
    saveBoxPlotPng(path, "t", "y", {{"g", {1, 2, 3}}});
    FAIL() << "saveBoxPlotPng did not throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace tether
