#include "caoa/render/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>

#include "caoa/render/draw.h"
#include "caoa/render/font.h"
#include "caoa/util/check.h"

namespace caoa {
namespace {

constexpr Rgb kAxisColor(70, 70, 70);
constexpr Rgb kGridColor(228, 228, 228);
constexpr Rgb kTextColor(25, 25, 25);
constexpr int kMinChartWidth = 200;
constexpr int kMinChartHeight = 120;
constexpr double kInfinity = std::numeric_limits<double>::infinity();

// Sizes derived from the text scale, so that a larger chart gets a proportionally larger layout.
struct Style {
  int text_scale;  // Tick labels, axis labels, legend.
  int title_scale;
  int padding;
  int tick_length;
  float line_width;
  float marker_radius;

  int text_height() const { return LineHeight(text_scale); }
  int cap_height() const { return 7 * text_scale; }  // Glyph height above the baseline.
};

Style ChooseStyle(int width, int height) {
  const int scale = (width >= 600 && height >= 360) ? 2 : 1;
  return Style{scale, scale + 1, 6 * scale, 3 * scale, 1.25f * scale, 1.75f * scale};
}

// Decimals needed to tell ticks `step` apart (0 for integer steps).
int DecimalsForStep(double step) {
  if (!(step > 0.0) || step >= 1.0) return 0;
  return std::clamp(static_cast<int>(std::ceil(-std::log10(step) - 1e-9)), 0, 9);
}

std::string FormatFixed(double value, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", decimals, value);
  std::string text = buffer;
  if (text == "-0" || text.rfind("-0.", 0) == 0) {  // No "-0.0" for values that round to zero.
    if (text.find_first_not_of("-0.") == std::string::npos) text.erase(0, 1);
  }
  return text;
}

// The plot rectangle in pixels: x in [left, right), y in [top, bottom).
struct PlotArea {
  int left = 0;
  int top = 0;
  int right = 0;
  int bottom = 0;
  int width() const { return right - left; }
  int height() const { return bottom - top; }
};

// A linear or log value axis mapped onto a pixel interval: `lo` lands on the centre of the first
// pixel and `hi` on the centre of the last, which is where the frame is drawn.
class ValueAxis {
 public:
  ValueAxis(AxisTicks ticks, bool log) : ticks_(std::move(ticks)), log_(log) {}

  const AxisTicks& ticks() const { return ticks_; }
  // Fraction of the way from lo to hi.
  double Fraction(double value) const {
    if (log_) {
      return (std::log10(value) - std::log10(ticks_.lo)) /
             (std::log10(ticks_.hi) - std::log10(ticks_.lo));
    }
    return (value - ticks_.lo) / (ticks_.hi - ticks_.lo);
  }
  float ToX(double value, const PlotArea& area) const {
    return area.left + 0.5f + static_cast<float>(Fraction(value)) * (area.width() - 1);
  }
  float ToY(double value, const PlotArea& area) const {
    return area.bottom - 0.5f - static_cast<float>(Fraction(value)) * (area.height() - 1);
  }
  std::string Label(double value) const {
    return log_ ? FormatTick(value, 0.0) : FormatTick(value, ticks_.step);
  }
  int MaxLabelWidth(int scale) const {
    int width = 0;
    for (double value : ticks_.values) width = std::max(width, TextWidth(Label(value), scale));
    return width;
  }

 private:
  AxisTicks ticks_;
  bool log_;
};

struct LegendEntry {
  std::string name;
  Rgb color;
};
enum class LegendKey { kLine, kBox };

int LegendSwatchWidth(const Style& style) { return 10 * style.text_scale; }
int LegendRowHeight(const Style& style) { return style.text_height() + 3 * style.text_scale; }

// Width of the legend column (0 without named entries), at most max_width.
int LegendWidth(const std::vector<LegendEntry>& entries, const Style& style, int max_width) {
  int names = 0;
  for (const LegendEntry& entry : entries) {
    names = std::max(names, TextWidth(entry.name, style.text_scale));
  }
  if (names == 0) return 0;
  return std::min(max_width, LegendSwatchWidth(style) + style.padding + names);
}

void DrawLegend(Image* image, const std::vector<LegendEntry>& entries, int x, int y, int width,
                const Style& style, LegendKey key) {
  if (width <= 0) return;
  const int swatch = LegendSwatchWidth(style);
  const int text_x = x + swatch + style.padding;
  for (size_t i = 0; i < entries.size(); ++i) {
    const int top = y + static_cast<int>(i) * LegendRowHeight(style);
    if (key == LegendKey::kLine) {
      const float middle = top + 0.5f * style.cap_height();
      DrawLine(image, x, middle, x + swatch, middle, entries[i].color, 1.5f * style.line_width);
      FillDisc(image, x + 0.5f * swatch, middle, style.marker_radius, entries[i].color);
    } else {
      FillRect(image, x, top, swatch, style.cap_height(), entries[i].color);
    }
    DrawText(image, FitText(entries[i].name, x + width - text_x, style.text_scale), text_x, top,
             kTextColor, style.text_scale);
  }
}

// The title band above the plot (0 when there is no title).
int TitleHeight(const std::string& title, const Style& style) {
  return title.empty() ? 0 : LineHeight(style.title_scale) + style.padding;
}

void DrawTitle(Image* image, const std::string& title, const Style& style) {
  if (title.empty()) return;
  int scale = style.title_scale;
  // Shrink a long title before resorting to shortening it.
  while (scale > 1 && TextWidth(title, scale) > image->width() - 2 * style.padding) --scale;
  DrawTextAnchored(image, FitText(title, image->width() - 2 * style.padding, scale),
                   image->width() / 2, style.padding, kTextColor, scale, TextAlign::kCenter);
}

// Plot area left of the legend column, below the title and above `bottom_extent` pixels of
// x-axis labels; `y_labels_width` is the widest y tick label.
PlotArea LayOutPlot(int width, int height, const Style& style, const std::string& title,
                    bool has_y_label, int y_labels_width, int bottom_extent, int legend_width,
                    int right_overhang) {
  PlotArea area;
  area.left = style.padding + (has_y_label ? style.text_height() + style.padding : 0) +
              y_labels_width + style.tick_length + style.padding / 2;
  area.top = style.padding + std::max(TitleHeight(title, style), style.text_height() / 2);
  const int right_margin =
      legend_width > 0 ? legend_width + 2 * style.padding : std::max(style.padding, right_overhang);
  area.right = width - right_margin;
  area.bottom = height - bottom_extent;
  CAOA_CHECK(area.width() >= 20 && area.height() >= 20)
      << "chart of " << width << "x" << height << " is too small for its labels";
  return area;
}

// Horizontal grid lines, ticks and labels of the value axis on the left of the plot.
void DrawValueAxisLeft(Image* image, const ValueAxis& axis, const PlotArea& area,
                       const Style& style) {
  for (double value : axis.ticks().values) {
    const int row = static_cast<int>(std::floor(axis.ToY(value, area)));
    FillRect(image, area.left, row, area.width(), 1, kGridColor);
    FillRect(image, area.left - style.tick_length, row, style.tick_length, 1, kAxisColor);
    DrawTextAnchored(image, axis.Label(value), area.left - style.tick_length - style.padding / 2,
                     row - style.cap_height() / 2, kTextColor, style.text_scale, TextAlign::kRight);
  }
}

// Vertical grid lines, ticks and labels of a numeric axis below the plot.
void DrawValueAxisBottom(Image* image, const ValueAxis& axis, const PlotArea& area,
                         const Style& style) {
  for (double value : axis.ticks().values) {
    const int column = static_cast<int>(std::floor(axis.ToX(value, area)));
    FillRect(image, column, area.top, 1, area.height(), kGridColor);
    FillRect(image, column, area.bottom, 1, style.tick_length, kAxisColor);
    DrawTextAnchored(image, axis.Label(value), column,
                     area.bottom + style.tick_length + style.padding / 2, kTextColor,
                     style.text_scale, TextAlign::kCenter);
  }
}

void DrawYLabel(Image* image, const std::string& label, const PlotArea& area, const Style& style) {
  if (label.empty()) return;
  const std::string fitted = FitText(label, area.height(), style.text_scale);
  DrawTextVertical(image, fitted, style.padding,
                   area.top + (area.height() - TextWidth(fitted, style.text_scale)) / 2, kTextColor,
                   style.text_scale);
}

// Ticks for [lo, hi], or exactly the fixed range where one is given (ticks outside it dropped).
AxisTicks TicksForRange(double lo, double hi, std::optional<double> fixed_lo,
                        std::optional<double> fixed_hi, int max_intervals) {
  AxisTicks ticks = NiceTicks(lo, hi, max_intervals);
  if (!fixed_lo && !fixed_hi) return ticks;
  if (fixed_lo) ticks.lo = *fixed_lo;
  if (fixed_hi) ticks.hi = *fixed_hi;
  const double tolerance = 1e-9 * ticks.step;
  std::vector<double> inside;
  for (double value : ticks.values) {
    if (value >= ticks.lo - tolerance && value <= ticks.hi + tolerance) inside.push_back(value);
  }
  ticks.values = std::move(inside);
  return ticks;
}

bool Usable(double x, double y, bool log_y) {
  return std::isfinite(x) && std::isfinite(y) && (!log_y || y > 0.0);
}

// Bars of a grouped bar chart: each category owns an equal slice of the plot width, whose middle
// kBarFraction holds the series' bars side by side.
struct BarLayout {
  static constexpr float kBarFraction = 0.8f;

  BarLayout(const PlotArea& area, int num_categories, int num_series)
      : left(area.left),
        group(static_cast<float>(area.width()) / num_categories),
        bar(kBarFraction * group / std::max(num_series, 1)) {}

  // Pixel columns [first, last) of bar `series` in group `category`, at least one wide; a one
  // pixel gap separates neighbouring bars that are wide enough.
  std::pair<int, int> BarColumns(int category, int series) const {
    const float start = left + category * group + 0.5f * (1.0f - kBarFraction) * group;
    const int first = static_cast<int>(std::lround(start + series * bar));
    const int last =
        static_cast<int>(std::lround(start + (series + 1) * bar)) - (bar >= 6.0f ? 1 : 0);
    return {first, std::max(last, first + 1)};
  }
  int GroupCenter(int category) const { return static_cast<int>(left + (category + 0.5f) * group); }

  int left;
  float group;
  float bar;
};

struct CategoryLabels {
  int scale;
  bool vertical;  // Rotated to read upwards.
  int extent;     // Height taken below the axis.
};

// Horizontal at the text scale if the widest label fits under its group, else at scale 1, else
// rotated (at the text scale when a line fits across the group) and shortened to a quarter of
// the chart height.
CategoryLabels ChooseCategoryLabels(const std::vector<std::string>& categories, int group_width,
                                    const Style& style, int chart_height) {
  int widest = 0;  // At scale 1; text width scales linearly.
  for (const std::string& category : categories) widest = std::max(widest, TextWidth(category, 1));
  for (int scale = style.text_scale; scale >= 1; --scale) {
    if (widest * scale <= group_width - 4) return {scale, false, LineHeight(scale)};
  }
  const int scale = LineHeight(style.text_scale) <= group_width ? style.text_scale : 1;
  return {scale, true, std::min(widest * scale, chart_height / 4)};
}

void DrawCategoryLabel(Image* image, const std::string& category, const CategoryLabels& labels,
                       int center_x, int top, float group_width) {
  if (labels.vertical) {
    DrawTextVertical(image, FitText(category, labels.extent, labels.scale),
                     center_x - LineHeight(labels.scale) / 2, top, kTextColor, labels.scale);
  } else {
    DrawTextAnchored(image, FitText(category, static_cast<int>(group_width) - 2, labels.scale),
                     center_x, top, kTextColor, labels.scale, TextAlign::kCenter);
  }
}

struct ValueLabels {
  int decimals;   // One more than the ticks need, at most 3.
  bool vertical;  // Rotated when the widest does not fit across a bar.
  int extent;     // Height the labels take above a bar.
};

ValueLabels ChooseValueLabels(const std::vector<std::vector<double>>& values, float bar_width,
                              int tick_decimals) {
  ValueLabels labels;
  labels.decimals = std::min(tick_decimals + 1, 3);
  int widest = 0;
  for (const std::vector<double>& row : values) {
    for (double value : row) {
      if (std::isfinite(value)) {
        widest = std::max(widest, TextWidth(FormatFixed(value, labels.decimals), 1));
      }
    }
  }
  labels.vertical = widest > bar_width + 2.0f;
  labels.extent = labels.vertical ? widest : LineHeight(1);
  return labels;
}

// Prints a bar's value (at scale 1) beyond its end: above a bar going up, below one going down.
// Where that would leave the plot (a fixed axis range), it goes just inside the bar's end instead,
// in black or white, whichever contrasts with the bar.
void DrawValueLabel(Image* image, const std::string& text, int center_x, int bar_end_y, bool up,
                    bool vertical, Rgb bar_color, const PlotArea& area, const Style& style) {
  const int length = vertical ? TextWidth(text, 1) : LineHeight(1);
  const int offset = 2 * style.text_scale;
  int top = up ? bar_end_y - offset - length : bar_end_y + offset;
  Rgb color = kTextColor;
  if (top < area.top || top + length > area.bottom) {
    top = up ? bar_end_y + offset : bar_end_y - offset - length;
    const int luma = (299 * bar_color.r + 587 * bar_color.g + 114 * bar_color.b) / 1000;
    color = luma < 140 ? colors::kWhite : colors::kBlack;
  }
  if (vertical) {
    DrawTextVertical(image, text, center_x - LineHeight(1) / 2, top, color, 1);
  } else {
    DrawTextAnchored(image, text, center_x, top, color, 1, TextAlign::kCenter);
  }
}

// A polyline through the usable points of a series (a gap where a point is not), with optional
// dots at the points.
void DrawSeries(Image* image, const LineSeries& line, Rgb color, const ValueAxis& x_axis,
                const ValueAxis& y_axis, const PlotArea& area, const Style& style, bool log_y,
                bool markers) {
  bool has_previous = false;
  float previous_x = 0.0f, previous_y = 0.0f;
  for (size_t i = 0; i < line.x.size(); ++i) {
    if (!Usable(line.x[i], line.y[i], log_y)) {
      has_previous = false;
      continue;
    }
    const float x = x_axis.ToX(line.x[i], area), y = y_axis.ToY(line.y[i], area);
    if (has_previous) DrawLine(image, previous_x, previous_y, x, y, color, style.line_width);
    if (markers) FillDisc(image, x, y, style.marker_radius, color);
    has_previous = true;
    previous_x = x;
    previous_y = y;
  }
}

}  // namespace

AxisTicks NiceTicks(double lo, double hi, int max_intervals) {
  CAOA_CHECK(std::isfinite(lo) && std::isfinite(hi)) << "range " << lo << ".." << hi;
  CAOA_CHECK_GE(max_intervals, 1);
  if (lo > hi) std::swap(lo, hi);
  if (hi - lo <= 1e-12 * std::max(std::abs(lo), std::abs(hi))) {
    const double pad = lo != 0.0 ? 0.1 * std::abs(lo) : 1.0;
    lo -= pad;
    hi += pad;
  }
  const double raw_step = (hi - lo) / max_intervals;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw_step)));
  double step = 10.0 * magnitude;
  for (double multiple : {1.0, 2.0, 5.0}) {
    // The tolerance keeps e.g. (0, 1, 5) at step 0.2 despite rounding in raw_step.
    if (multiple * magnitude >= raw_step * (1.0 - 1e-9)) {
      step = multiple * magnitude;
      break;
    }
  }
  const double first = std::floor(lo / step + 1e-9);
  const double last = std::ceil(hi / step - 1e-9);
  AxisTicks ticks;
  ticks.step = step;
  ticks.lo = first * step;
  ticks.hi = last * step;
  for (double i = first; i <= last; i += 1.0) {
    const double value = i * step;
    ticks.values.push_back(std::abs(value) < 1e-12 * step ? 0.0 : value);
  }
  return ticks;
}

AxisTicks LogTicks(double lo, double hi) {
  CAOA_CHECK(lo > 0.0 && hi >= lo && std::isfinite(hi)) << "log range " << lo << ".." << hi;
  int first = static_cast<int>(std::floor(std::log10(lo) + 1e-9));
  int last = static_cast<int>(std::ceil(std::log10(hi) - 1e-9));
  if (last == first) ++last;
  AxisTicks ticks;
  ticks.lo = std::pow(10.0, first);
  ticks.hi = std::pow(10.0, last);
  const bool with_subdivisions = last - first <= 2;
  for (int exponent = first; exponent <= last; ++exponent) {
    const double decade = std::pow(10.0, exponent);
    ticks.values.push_back(decade);
    if (with_subdivisions && exponent < last) {
      ticks.values.push_back(2.0 * decade);
      ticks.values.push_back(5.0 * decade);
    }
  }
  return ticks;
}

std::string FormatTick(double value, double step) {
  const double magnitude = std::abs(value);
  const bool tiny = step > 0.0 ? step < 1e-4 : magnitude < 1e-4;  // A residue of 0 is not tiny.
  if (magnitude != 0.0 && (magnitude >= 1e6 || tiny)) {
    char buffer[32];
    std::snprintf(buffer, sizeof(buffer), "%.3g", value);
    return buffer;
  }
  if (step > 0.0) return FormatFixed(value, DecimalsForStep(step));
  // No step (log axes): as few decimals as the value itself needs.
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%g", value);
  return buffer;
}

LineChart& LineChart::AddSeries(std::string name, std::vector<double> x, std::vector<double> y) {
  series.push_back(LineSeries{std::move(name), std::move(x), std::move(y), std::nullopt});
  return *this;
}

Image LineChart::Render() const {
  CAOA_CHECK(width >= kMinChartWidth && height >= kMinChartHeight)
      << "chart size " << width << "x" << height;
  double x_lo = kInfinity, x_hi = -kInfinity, y_lo = kInfinity, y_hi = -kInfinity;
  for (const LineSeries& line : series) {
    CAOA_CHECK_EQ(line.x.size(), line.y.size());
    for (size_t i = 0; i < line.x.size(); ++i) {
      if (!Usable(line.x[i], line.y[i], log_y)) continue;
      x_lo = std::min(x_lo, line.x[i]);
      x_hi = std::max(x_hi, line.x[i]);
      y_lo = std::min(y_lo, line.y[i]);
      y_hi = std::max(y_hi, line.y[i]);
    }
  }
  if (x_lo > x_hi) {  // No data: an empty frame.
    x_lo = 0.0, x_hi = 1.0;
    y_lo = log_y ? 0.1 : 0.0, y_hi = 1.0;
  }
  const Style style = ChooseStyle(width, height);
  const ValueAxis x_axis(NiceTicks(x_lo, x_hi, std::clamp(width / 80, 3, 10)), false);
  const ValueAxis y_axis(
      log_y ? LogTicks(y_lo, y_hi) : NiceTicks(y_lo, y_hi, std::clamp(height / 80, 3, 10)), log_y);

  std::vector<LegendEntry> legend;
  for (size_t i = 0; i < series.size(); ++i) {
    if (series[i].name.empty()) continue;
    legend.push_back({series[i].name, series[i].color.value_or(PaletteColor(static_cast<int>(i)))});
  }
  const int legend_width = LegendWidth(legend, style, width / 3);
  const int bottom_extent = style.tick_length + style.padding / 2 + style.text_height() +
                            (x_label.empty() ? 0 : style.padding + style.text_height()) +
                            style.padding;
  const int last_label_half =
      TextWidth(x_axis.Label(x_axis.ticks().values.back()), style.text_scale) / 2 + 2;
  const PlotArea area = LayOutPlot(width, height, style, title, !y_label.empty(),
                                   y_axis.MaxLabelWidth(style.text_scale), bottom_extent,
                                   legend_width, last_label_half);

  Image image(width, height, colors::kWhite);
  DrawTitle(&image, title, style);
  DrawValueAxisLeft(&image, y_axis, area, style);
  DrawValueAxisBottom(&image, x_axis, area, style);
  DrawRect(&image, area.left, area.top, area.width(), area.height(), kAxisColor);
  DrawYLabel(&image, y_label, area, style);
  if (!x_label.empty()) {
    DrawTextAnchored(&image, FitText(x_label, area.width(), style.text_scale),
                     area.left + area.width() / 2, height - style.padding - style.text_height(),
                     kTextColor, style.text_scale, TextAlign::kCenter);
  }

  for (size_t s = 0; s < series.size(); ++s) {
    DrawSeries(&image, series[s], series[s].color.value_or(PaletteColor(static_cast<int>(s))),
               x_axis, y_axis, area, style, log_y,
               static_cast<int>(series[s].x.size()) <= max_points_with_markers);
  }
  DrawLegend(&image, legend, area.right + style.padding, area.top + style.padding / 2, legend_width,
             style, LegendKey::kLine);
  return image;
}

Image BarChart::Render() const {
  CAOA_CHECK(width >= kMinChartWidth && height >= kMinChartHeight)
      << "chart size " << width << "x" << height;
  CAOA_CHECK(!categories.empty()) << "bar chart without categories";
  CAOA_CHECK_EQ(values.size(), series_names.size());
  double lo = 0.0, hi = 0.0;  // Bars start at zero, so the range always holds it.
  for (const std::vector<double>& row : values) {
    CAOA_CHECK_EQ(row.size(), categories.size());
    for (double value : row) {
      if (!std::isfinite(value)) continue;
      lo = std::min(lo, value);
      hi = std::max(hi, value);
    }
  }
  if (lo == hi) hi = lo + 1.0;
  if (y_min) lo = *y_min;
  if (y_max) hi = *y_max;
  CAOA_CHECK(lo < hi) << "bar chart range " << lo << ".." << hi;

  const Style style = ChooseStyle(width, height);
  const int num_series = static_cast<int>(series_names.size());
  const int num_categories = static_cast<int>(categories.size());
  const int max_intervals = std::clamp(height / 80, 3, 10);
  std::vector<LegendEntry> legend;
  for (int s = 0; s < num_series; ++s) {
    legend.push_back(
        {series_names[s], s < static_cast<int>(colors.size()) ? colors[s] : PaletteColor(s)});
  }
  const int legend_width = LegendWidth(legend, style, width / 3);
  const auto area_for = [&](const AxisTicks& ticks, int bottom_extent) {
    return LayOutPlot(width, height, style, title, !y_label.empty(),
                      ValueAxis(ticks, false).MaxLabelWidth(style.text_scale), bottom_extent,
                      legend_width, style.padding);
  };

  // The plot width (hence the room under each group) does not depend on the bottom margin, so
  // the category labels can be laid out from a provisional area.
  AxisTicks ticks = TicksForRange(lo, hi, y_min, y_max, max_intervals);
  const CategoryLabels labels = ChooseCategoryLabels(
      categories, area_for(ticks, height / 2).width() / num_categories, style, height);
  const int bottom_extent = style.tick_length + style.padding / 2 + labels.extent + style.padding;
  PlotArea area = area_for(ticks, bottom_extent);
  const ValueLabels value_labels = ChooseValueLabels(
      values, BarLayout(area, num_categories, num_series).bar, DecimalsForStep(ticks.step));
  const bool raise_top = show_values && !y_max && hi > 0.0;
  const bool lower_bottom = show_values && !y_min && lo < 0.0;
  if (raise_top || lower_bottom) {
    // Widen the range (unless fixed) so that labels fit beyond the longest bars.
    const int room = value_labels.extent + 3 * style.text_scale;
    const double fraction = std::min(0.3, static_cast<double>(room) / area.height());
    const double extra = fraction / (1.0 - fraction * (raise_top + lower_bottom)) * (hi - lo);
    ticks = TicksForRange(lower_bottom ? lo - extra : lo, raise_top ? hi + extra : hi, y_min, y_max,
                          max_intervals);
    area = area_for(ticks, bottom_extent);
  }
  const ValueAxis axis(ticks, false);
  const BarLayout layout(area, num_categories, num_series);

  Image image(width, height, colors::kWhite);
  DrawTitle(&image, title, style);
  DrawValueAxisLeft(&image, axis, area, style);
  DrawYLabel(&image, y_label, area, style);
  const float baseline_y = axis.ToY(std::clamp(0.0, ticks.lo, ticks.hi), area);
  for (int c = 0; c < num_categories; ++c) {
    for (int s = 0; s < num_series; ++s) {
      const double value = values[s][c];
      if (!std::isfinite(value)) continue;
      const auto [x0, x1] = layout.BarColumns(c, s);
      const float value_y = axis.ToY(std::clamp(value, ticks.lo, ticks.hi), area);
      const int y0 = static_cast<int>(std::floor(std::min(value_y, baseline_y)));
      const int y1 = static_cast<int>(std::floor(std::max(value_y, baseline_y)));
      FillRect(&image, x0, y0, x1 - x0, y1 - y0 + 1, legend[s].color);
      if (show_values) {
        const bool up = value >= 0.0;
        DrawValueLabel(&image, FormatFixed(value, value_labels.decimals), (x0 + x1) / 2,
                       up ? y0 : y1 + 1, up, value_labels.vertical, legend[s].color, area, style);
      }
    }
    DrawCategoryLabel(&image, categories[c], labels, layout.GroupCenter(c),
                      area.bottom + style.tick_length + style.padding / 2, layout.group);
  }
  if (ticks.lo < 0.0 && ticks.hi > 0.0) {  // Zero line between bars going up and down.
    FillRect(&image, area.left, static_cast<int>(std::floor(baseline_y)), area.width(), 1,
             kAxisColor);
  }
  DrawRect(&image, area.left, area.top, area.width(), area.height(), kAxisColor);
  DrawLegend(&image, legend, area.right + style.padding, area.top + style.padding / 2, legend_width,
             style, LegendKey::kBox);
  return image;
}

}  // namespace caoa
