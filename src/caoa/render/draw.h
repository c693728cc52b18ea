// 2D drawing primitives on an Image. Coordinates are continuous pixel coordinates: pixel (x, y)
// spans [x, x+1) x [y, y+1), so a 1-pixel line through pixel centres uses x + 0.5. Lines, circles
// and discs are anti-aliased (blended by coverage); rectangles take integer pixel coordinates and
// are exact. Everything is clipped to the image.
#pragma once

#include "caoa/render/color.h"

namespace caoa {

class Image;

// A line with round caps of the given thickness in pixels.
void DrawLine(Image* image, float x0, float y0, float x1, float y1, Rgb color,
              float thickness = 1.0f);
// Fills pixels x in [x, x + width), y in [y, y + height).
void FillRect(Image* image, int x, int y, int width, int height, Rgb color);
// The outline of the same rectangle, `thickness` pixels wide, drawn inside it.
void DrawRect(Image* image, int x, int y, int width, int height, Rgb color, int thickness = 1);
// A filled disc centred at (center_x, center_y).
void FillDisc(Image* image, float center_x, float center_y, float radius, Rgb color);
// A ring of the given thickness centred on the circle of `radius`.
void DrawCircle(Image* image, float center_x, float center_y, float radius, Rgb color,
                float thickness = 1.0f);

}  // namespace caoa
