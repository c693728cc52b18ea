// Line charts (learning curves) and grouped bar charts (benchmark tables) rendered to images,
// with titles, axis labels, automatic "nice" ticks and legends.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "caoa/render/color.h"
#include "caoa/render/image.h"

namespace caoa {

struct AxisTicks {
  double lo = 0.0;  // Axis range; ticks lie in [lo, hi].
  double hi = 1.0;
  double step = 0.0;           // Distance between linear ticks (0 for log axes).
  std::vector<double> values;  // Ascending.
};

// Linear ticks at multiples of a step of 1, 2 or 5 times a power of ten, chosen as the smallest
// such step giving at most `max_intervals` intervals; the range is widened outwards to multiples of
// the step. (0, 0.87) gives step 0.2 and ticks 0, 0.2, ..., 1. An empty range (lo == hi) is
// widened around the value first. Throws caoa::Error on non-finite input or max_intervals < 1.
AxisTicks NiceTicks(double lo, double hi, int max_intervals = 5);
// Log-scale ticks at powers of ten, plus 2 and 5 times them when the range spans at most two
// decades; the range is widened to whole decades. Throws caoa::Error unless 0 < lo <= hi.
AxisTicks LogTicks(double lo, double hi);
// A tick label with just enough decimals for the tick step: FormatTick(0.4, 0.2) = "0.4",
// FormatTick(250, 50) = "250"; very large or small values use exponent notation.
std::string FormatTick(double value, double step);

struct LineSeries {
  std::string name;  // Shown in the legend when not empty.
  std::vector<double> x;
  std::vector<double>
      y;  // Same length as x; non-finite values (or <= 0 on a log axis) break the line.
  std::optional<Rgb> color;  // PaletteColor(series index) when unset.
};

struct LineChart {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::vector<LineSeries> series;
  bool log_y = false;
  // Draws a dot at every point of series with at most this many points.
  int max_points_with_markers = 60;
  int width = 900;
  int height = 540;

  LineChart& AddSeries(std::string name, std::vector<double> x, std::vector<double> y);
  // Throws caoa::Error when a series' x and y lengths differ or the size is below 200 x 120.
  Image Render() const;
};

struct BarChart {
  std::string title;
  std::string y_label;
  std::vector<std::string> categories;      // Groups along the x axis.
  std::vector<std::string> series_names;    // Bars within a group, shown in the legend.
  std::vector<std::vector<double>> values;  // values[series][category]; NaN leaves a gap.
  std::vector<Rgb> colors;                  // Per series; PaletteColor(series index) where missing.
  bool show_values = false;                 // Prints each bar's value above it.
  std::optional<double> y_min;  // Fixed axis range; by default it spans 0 and all values.
  std::optional<double> y_max;
  int width = 900;
  int height = 540;

  // Throws caoa::Error when values is not series_names.size() x categories.size(), there are no
  // categories, or the size is below 200 x 120.
  Image Render() const;
};

}  // namespace caoa
