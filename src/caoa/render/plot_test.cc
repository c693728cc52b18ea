#include "caoa/render/plot.h"

#include <gtest/gtest.h>

#include <cmath>

#include "caoa/util/check.h"
#include "caoa/util/random.h"

namespace caoa {
namespace {

int CountColor(const Image& image, Rgb color) {
  int count = 0;
  for (Rgb pixel : image.pixels()) count += pixel == color;
  return count;
}

bool IsNiceStep(double step) {
  const double mantissa = step / std::pow(10.0, std::floor(std::log10(step)));
  return std::abs(mantissa - 1) < 1e-9 || std::abs(mantissa - 2) < 1e-9 ||
         std::abs(mantissa - 5) < 1e-9;
}

TEST(Ticks, ZeroToPointEightSeven) {
  const AxisTicks ticks = NiceTicks(0.0, 0.87, 5);
  EXPECT_DOUBLE_EQ(ticks.step, 0.2);
  ASSERT_EQ(ticks.values.size(), 6u);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(ticks.values[i], 0.2 * i, 1e-12);
  EXPECT_DOUBLE_EQ(ticks.lo, 0.0);
  EXPECT_NEAR(ticks.hi, 1.0, 1e-12);
}

TEST(Ticks, ExactMultiplesAreNotWidened) {
  const AxisTicks ticks = NiceTicks(0.0, 1.0, 5);
  EXPECT_DOUBLE_EQ(ticks.step, 0.2);
  EXPECT_NEAR(ticks.hi, 1.0, 1e-12);
  EXPECT_EQ(ticks.values.size(), 6u);
  const AxisTicks negative = NiceTicks(-3.2, 7.9, 5);
  EXPECT_DOUBLE_EQ(negative.step, 5.0);
  EXPECT_EQ(negative.values, (std::vector<double>{-5, 0, 5, 10}));
}

TEST(Ticks, RandomRangesGiveNiceCoveringTicks) {
  Rng rng(11);
  for (int trial = 0; trial < 500; ++trial) {
    const double center = rng.Normal(0.0, 100.0);
    const double span = std::pow(10.0, rng.Uniform(-4, 5));
    const double lo = center - rng.Uniform() * span, hi = lo + span;
    const int max_intervals = rng.UniformInt(1, 10);
    const AxisTicks ticks = NiceTicks(lo, hi, max_intervals);
    ASSERT_GE(ticks.values.size(), 2u);
    EXPECT_TRUE(IsNiceStep(ticks.step)) << ticks.step;
    EXPECT_LE(ticks.lo, lo);
    EXPECT_GE(ticks.hi, hi);
    EXPECT_LE(static_cast<int>(ticks.values.size()) - 1, max_intervals + 2);
    // No interval is wasted: the range ends less than one step beyond the data.
    EXPECT_LT(lo - ticks.lo, ticks.step * (1 + 1e-9));
    EXPECT_LT(ticks.hi - hi, ticks.step * (1 + 1e-9));
    for (size_t i = 1; i < ticks.values.size(); ++i) {
      EXPECT_NEAR(ticks.values[i] - ticks.values[i - 1], ticks.step, 1e-6 * ticks.step);
    }
  }
}

TEST(Ticks, DegenerateAndInvalidRanges) {
  const AxisTicks single = NiceTicks(2.0, 2.0);
  EXPECT_LT(single.lo, 2.0);
  EXPECT_GT(single.hi, 2.0);
  const AxisTicks zero = NiceTicks(0.0, 0.0);
  EXPECT_LT(zero.lo, 0.0);
  EXPECT_GT(zero.hi, 0.0);
  const AxisTicks reversed = NiceTicks(5.0, 1.0);
  EXPECT_LE(reversed.lo, 1.0);
  EXPECT_GE(reversed.hi, 5.0);
  EXPECT_THROW(NiceTicks(0.0, std::nan("")), Error);
  EXPECT_THROW(NiceTicks(0.0, 1.0, 0), Error);
}

TEST(Ticks, LogTicks) {
  const AxisTicks wide = LogTicks(0.003, 40.0);
  EXPECT_DOUBLE_EQ(wide.lo, 1e-3);
  EXPECT_DOUBLE_EQ(wide.hi, 100.0);
  ASSERT_EQ(wide.values.size(), 6u);  // Decades only over five decades.
  EXPECT_NEAR(wide.values[2], 0.1, 1e-12);
  const AxisTicks narrow = LogTicks(0.3, 0.8);
  EXPECT_NEAR(narrow.lo, 0.1, 1e-12);
  EXPECT_DOUBLE_EQ(narrow.hi, 1.0);
  EXPECT_EQ(narrow.values.size(), 4u);  // 0.1, 0.2, 0.5, 1.
  const AxisTicks one = LogTicks(1.0, 1.0);
  EXPECT_LT(one.lo, one.hi);
  EXPECT_THROW(LogTicks(0.0, 1.0), Error);
  EXPECT_THROW(LogTicks(2.0, 1.0), Error);
}

TEST(Ticks, Format) {
  EXPECT_EQ(FormatTick(0.4, 0.2), "0.4");
  EXPECT_EQ(FormatTick(0.0, 0.2), "0.0");
  EXPECT_EQ(FormatTick(1.0, 0.2), "1.0");
  EXPECT_EQ(FormatTick(250.0, 50.0), "250");
  EXPECT_EQ(FormatTick(0.05, 0.05), "0.05");
  EXPECT_EQ(FormatTick(-0.6, 0.2), "-0.6");
  EXPECT_EQ(FormatTick(1e-12, 0.2), "0.0");  // A rounding residue prints as zero.
  EXPECT_EQ(FormatTick(2e7, 5e6), "2e+07");
  EXPECT_EQ(FormatTick(0.001, 0.0), "0.001");
}

TEST(LineChart, RendersRequestedSizeWithSeriesAndLegend) {
  LineChart chart;
  chart.title = "Learning curve";
  chart.x_label = "epoch";
  chart.y_label = "loss";
  std::vector<double> epochs, train, validation;
  for (int epoch = 1; epoch <= 40; ++epoch) {
    epochs.push_back(epoch);
    train.push_back(2.0 * std::exp(-0.1 * epoch) + 0.05);
    validation.push_back(2.1 * std::exp(-0.08 * epoch) + 0.12);
  }
  chart.AddSeries("train", epochs, train).AddSeries("validation", epochs, validation);
  chart.series[1].color = Rgb(10, 200, 30);
  chart.width = 700;
  chart.height = 420;
  const Image image = chart.Render();
  EXPECT_EQ(image.width(), 700);
  EXPECT_EQ(image.height(), 420);
  EXPECT_GT(CountPixelsNotEqual(image, colors::kWhite), 5000);
  EXPECT_GT(CountColor(image, PaletteColor(0)), 200);
  EXPECT_GT(CountColor(image, Rgb(10, 200, 30)), 200);

  chart.log_y = true;
  chart.width = 320;
  chart.height = 200;
  const Image log_image = chart.Render();
  EXPECT_EQ(log_image.width(), 320);
  EXPECT_EQ(log_image.height(), 200);
  EXPECT_GT(CountColor(log_image, PaletteColor(0)), 50);
}

TEST(LineChart, EmptyAndBrokenSeries) {
  LineChart empty;
  EXPECT_GT(CountPixelsNotEqual(empty.Render(), colors::kWhite), 1000);  // Frame and ticks.
  LineChart gaps;
  gaps.AddSeries("with gaps", {0, 1, 2, 3, 4}, {1, std::nan(""), 3, -1, 5});
  gaps.log_y = true;  // -1 cannot be shown on a log axis: skipped like NaN.
  EXPECT_GT(CountColor(gaps.Render(), PaletteColor(0)), 10);
  LineChart mismatched;
  mismatched.AddSeries("bad", {0, 1}, {1});
  EXPECT_THROW(mismatched.Render(), Error);
  mismatched.series[0].y.push_back(2);
  mismatched.width = 50;
  EXPECT_THROW(mismatched.Render(), Error);
}

BarChart BenchmarkChart() {
  BarChart chart;
  chart.title = "Per-class alignment accuracy";
  chart.y_label = "accuracy";
  chart.categories = {"bathtub", "bookshelf", "cabinet",   "chair", "display",
                      "sofa",    "table",     "trash bin", "other"};
  chart.series_names = {"FPFH", "SHOT", "Li et al.", "3DMatch", "Scan2CAD"};
  Rng rng(5);
  for (size_t s = 0; s < chart.series_names.size(); ++s) {
    chart.values.emplace_back();
    for (size_t c = 0; c < chart.categories.size(); ++c) {
      chart.values.back().push_back(rng.Uniform(0.0, 0.8));
    }
  }
  return chart;
}

TEST(BarChart, GroupedBarsWithLegendAndValues) {
  BarChart chart = BenchmarkChart();
  chart.show_values = true;
  const Image image = chart.Render();
  EXPECT_EQ(image.width(), 900);
  EXPECT_EQ(image.height(), 540);
  for (int s = 0; s < 5; ++s) EXPECT_GT(CountColor(image, PaletteColor(s)), 300) << s;
  // A fixed range and a narrow chart (rotated category labels) still render.
  chart.y_min = 0.0;
  chart.y_max = 1.0;
  chart.width = 400;
  chart.height = 300;
  const Image narrow = chart.Render();
  EXPECT_EQ(narrow.width(), 400);
  EXPECT_EQ(narrow.height(), 300);
  EXPECT_GT(CountColor(narrow, PaletteColor(4)), 50);
}

TEST(BarChart, BarHeightsFollowValues) {
  BarChart chart;
  chart.categories = {"a", "b"};
  chart.series_names = {"only"};
  chart.values = {{1.0, 0.5}};
  chart.colors = {colors::kBlue};
  chart.y_min = 0.0;
  chart.y_max = 1.0;
  const Image image = chart.Render();
  // Column-wise blue counts: the first bar is twice as tall as the second.
  int tallest_first = 0, tallest_second = 0;
  for (int x = 0; x < image.width(); ++x) {
    int column = 0;
    for (int y = 0; y < image.height(); ++y) column += image(x, y) == colors::kBlue;
    (x < image.width() / 2 ? tallest_first : tallest_second) =
        std::max(x < image.width() / 2 ? tallest_first : tallest_second, column);
  }
  EXPECT_GT(tallest_second, 50);
  EXPECT_NEAR(static_cast<double>(tallest_first) / tallest_second, 2.0, 0.05);
}

TEST(BarChart, NegativeValuesAndErrors) {
  BarChart chart;
  chart.categories = {"gain", "loss"};
  chart.series_names = {"delta"};
  chart.values = {{0.3, -0.2}};
  chart.show_values = true;
  EXPECT_GT(CountColor(chart.Render(), PaletteColor(0)), 100);
  chart.values = {{0.3}};
  EXPECT_THROW(chart.Render(), Error);
  chart.values = {{0.3, 0.1}, {0.2, 0.2}};  // Two rows for one series name.
  EXPECT_THROW(chart.Render(), Error);
  chart.values = {{0.3, 0.1}};
  chart.categories.clear();
  EXPECT_THROW(chart.Render(), Error);
}

}  // namespace
}  // namespace caoa
