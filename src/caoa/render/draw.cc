#include "caoa/render/draw.h"

#include <algorithm>
#include <cmath>

#include "caoa/render/image.h"
#include "caoa/render/segment_pixels.h"
#include "caoa/util/check.h"

namespace caoa {
namespace {

// Fraction of a pixel covered by a shape edge at signed distance `inside` (positive inside),
// approximated by a one-pixel-wide linear ramp centred on the edge.
float EdgeCoverage(float inside) { return std::clamp(inside + 0.5f, 0.0f, 1.0f); }

// Visits the pixels of the square around a circle of `reach` and blends by coverage(distance).
template <typename Coverage>
void BlendAroundCenter(Image* image, float center_x, float center_y, float reach, Rgb color,
                       Coverage&& coverage) {
  if (!std::isfinite(center_x) || !std::isfinite(center_y) || !std::isfinite(reach)) return;
  using render_internal::FloorClamped;
  const int x_begin = FloorClamped(center_x - reach, 0, image->width());
  const int x_end = FloorClamped(center_x + reach, -1, image->width() - 1);
  const int y_begin = FloorClamped(center_y - reach, 0, image->height());
  const int y_end = FloorClamped(center_y + reach, -1, image->height() - 1);
  for (int y = y_begin; y <= y_end; ++y) {
    for (int x = x_begin; x <= x_end; ++x) {
      const float distance = std::hypot(x + 0.5f - center_x, y + 0.5f - center_y);
      image->Blend(x, y, color, coverage(distance));
    }
  }
}

}  // namespace

void DrawLine(Image* image, float x0, float y0, float x1, float y1, Rgb color, float thickness) {
  CAOA_CHECK(image != nullptr);
  const float half = 0.5f * std::max(thickness, 0.0f);
  render_internal::ForEachPixelNearSegment(
      x0, y0, x1, y1, half + 0.5f, image->width(), image->height(),
      [&](int x, int y, float distance, float /*t*/) {
        image->Blend(x, y, color, EdgeCoverage(half - distance));
      });
}

void FillRect(Image* image, int x, int y, int width, int height, Rgb color) {
  CAOA_CHECK(image != nullptr);
  const int x_begin = std::max(0, x), x_end = std::min(image->width(), x + width);
  const int y_begin = std::max(0, y), y_end = std::min(image->height(), y + height);
  for (int row = y_begin; row < y_end; ++row) {
    for (int column = x_begin; column < x_end; ++column) (*image)(column, row) = color;
  }
}

void DrawRect(Image* image, int x, int y, int width, int height, Rgb color, int thickness) {
  thickness = std::min({thickness, width, height});
  if (thickness <= 0) return;
  FillRect(image, x, y, width, thickness, color);
  FillRect(image, x, y + height - thickness, width, thickness, color);
  FillRect(image, x, y, thickness, height, color);
  FillRect(image, x + width - thickness, y, thickness, height, color);
}

void FillDisc(Image* image, float center_x, float center_y, float radius, Rgb color) {
  CAOA_CHECK(image != nullptr);
  if (!(radius > 0.0f)) return;
  BlendAroundCenter(image, center_x, center_y, radius + 0.5f, color,
                    [radius](float distance) { return EdgeCoverage(radius - distance); });
}

void DrawCircle(Image* image, float center_x, float center_y, float radius, Rgb color,
                float thickness) {
  CAOA_CHECK(image != nullptr);
  const float half = 0.5f * std::max(thickness, 0.0f);
  if (!(radius >= 0.0f) || half <= 0.0f) return;
  BlendAroundCenter(image, center_x, center_y, radius + half + 0.5f, color, [&](float distance) {
    return EdgeCoverage(half - std::abs(distance - radius));
  });
}

}  // namespace caoa
