// Internal to caoa_render: enumerates the pixels near a 2D segment, shared by the anti-aliased
// 2D line drawing (draw.cc) and the depth-tested 3D lines of the rasteriser (raster.cc).
#pragma once

#include <algorithm>
#include <cmath>
#include <utility>

namespace caoa::render_internal {

// floor(value) limited to [low, high] without overflowing int for huge or infinite values.
inline int FloorClamped(float value, int low, int high) {
  return static_cast<int>(
      std::clamp(std::floor(value), static_cast<float>(low), static_cast<float>(high)));
}

// Clips the segment to the rectangle [low_x, high_x] x [low_y, high_y] (Liang-Barsky, in double
// so that far-away ends keep the visible part accurate). On success the segment is replaced by
// the clipped one and [*t_begin, *t_end] is its parameter range on the original.
inline bool ClipSegmentToRect(double low_x, double low_y, double high_x, double high_y, float* x0,
                              float* y0, float* x1, float* y1, float* t_begin, float* t_end) {
  const double start_x = *x0, start_y = *y0;
  const double dx = static_cast<double>(*x1) - start_x, dy = static_cast<double>(*y1) - start_y;
  double begin = 0.0, end = 1.0;
  // Each side as (p, q): the segment is inside where t * p <= q.
  const double sides[4][2] = {{-dx, start_x - low_x},
                              {dx, high_x - start_x},
                              {-dy, start_y - low_y},
                              {dy, high_y - start_y}};
  for (const auto& side : sides) {
    const double p = side[0], q = side[1];
    if (p == 0.0) {
      if (q < 0.0) return false;
      continue;
    }
    const double t = q / p;
    if (p < 0.0) {
      begin = std::max(begin, t);
    } else {
      end = std::min(end, t);
    }
  }
  if (!(begin <= end)) return false;
  *x0 = static_cast<float>(start_x + begin * dx);
  *y0 = static_cast<float>(start_y + begin * dy);
  *x1 = static_cast<float>(start_x + end * dx);
  *y1 = static_cast<float>(start_y + end * dy);
  *t_begin = static_cast<float>(begin);
  *t_end = static_cast<float>(end);
  return true;
}

// Calls visit(x, y, distance, t) for every pixel (x, y) of a width x height image whose centre
// lies within `reach` of the segment (x0, y0)-(x1, y1); `t` in [0, 1] locates the closest point
// of the segment (0 at the first end). Cost is proportional to length x reach, not to the area
// of the segment's bounding box: it walks the major axis and scans a band across it. Segments
// are first clipped to the image grown by `reach`, so ends far outside cost nothing.
template <typename Visit>
void ForEachPixelNearSegment(float x0, float y0, float x1, float y1, float reach, int width,
                             int height, Visit&& visit) {
  if (!std::isfinite(x0) || !std::isfinite(y0) || !std::isfinite(x1) || !std::isfinite(y1)) return;
  float t_begin = 0.0f, t_end = 1.0f;
  const double margin = reach + 1.0;
  if (!ClipSegmentToRect(-margin, -margin, width + margin, height + margin, &x0, &y0, &x1, &y1,
                         &t_begin, &t_end)) {
    return;
  }
  const float t_span = t_end - t_begin;
  const bool steep = std::abs(y1 - y0) > std::abs(x1 - x0);
  // Major axis `a`, minor axis `b`; the coordinates are swapped back before visiting.
  const float a0 = steep ? y0 : x0, b0 = steep ? x0 : y0;
  const float a1 = steep ? y1 : x1, b1 = steep ? x1 : y1;
  const int major_size = steep ? height : width;
  const int minor_size = steep ? width : height;
  const float da = a1 - a0, db = b1 - b0;
  const float length_squared = da * da + db * db;
  const float slope = da != 0.0f ? db / da : 0.0f;
  // Half width of the band along the minor axis that holds every pixel within reach (+1 for the
  // pixel-centre offset and rounding).
  const float half_band = reach * std::sqrt(1.0f + slope * slope) + 1.0f;
  const int a_begin = FloorClamped(std::min(a0, a1) - reach, 0, major_size);
  const int a_end = FloorClamped(std::max(a0, a1) + reach, -1, major_size - 1);
  const float reach_squared = reach * reach;
  for (int a = a_begin; a <= a_end; ++a) {
    const float a_center = a + 0.5f;
    const float t_line = da != 0.0f ? std::clamp((a_center - a0) / da, 0.0f, 1.0f) : 0.0f;
    const float b_line = b0 + t_line * db;
    const int b_begin = FloorClamped(b_line - half_band, 0, minor_size);
    const int b_end = FloorClamped(b_line + half_band, -1, minor_size - 1);
    for (int b = b_begin; b <= b_end; ++b) {
      const float b_center = b + 0.5f;
      const float t =
          length_squared > 0.0f
              ? std::clamp(((a_center - a0) * da + (b_center - b0) * db) / length_squared, 0.0f,
                           1.0f)
              : 0.0f;
      const float error_a = a0 + t * da - a_center;
      const float error_b = b0 + t * db - b_center;
      const float distance_squared = error_a * error_a + error_b * error_b;
      if (distance_squared > reach_squared) continue;
      const float distance = std::sqrt(distance_squared);
      const float t_original = t_begin + t * t_span;
      if (steep) {
        visit(b, a, distance, t_original);
      } else {
        visit(a, b, distance, t_original);
      }
    }
  }
}

}  // namespace caoa::render_internal
