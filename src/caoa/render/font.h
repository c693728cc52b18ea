// Text with a built-in monospaced bitmap font: 5x7 glyphs (capitals and digits 7 rows tall, two
// more rows for descenders) on a 6 x 11 cell, for ASCII 32..126, scaled by an integer factor.
// Other characters draw as '?'; '\n' starts a new line.
#pragma once

#include <string>

#include "caoa/render/color.h"

namespace caoa {

class Image;

constexpr int kGlyphColumns = 5;
constexpr int kGlyphRows = 9;     // 7 above the baseline, 2 below.
constexpr int kGlyphAdvance = 6;  // Horizontal distance between glyph origins (1 column gap).
constexpr int kLineAdvance = 11;  // Vertical distance between lines (2 rows gap).

// A pixel rectangle: [x, x + width) x [y, y + height).
struct TextBounds {
  int x = 0;
  int y = 0;
  int width = 0;
  int height = 0;
};

enum class TextAlign { kLeft, kCenter, kRight };

// Whether glyph pixel (column, row) of character `c` is set; column < 5, row < 9.
bool GlyphPixel(char c, int column, int row);

// Size of the text drawn at `scale` (an integer >= 1): every glyph pixel becomes a scale x scale
// block. The width excludes the gap after the last glyph; an empty string has zero width.
int TextWidth(const std::string& text, int scale = 1);
int TextHeight(const std::string& text, int scale = 1);
// Height of one line of text (glyph cell with descenders, without the line gap).
inline int LineHeight(int scale = 1) { return kGlyphRows * scale; }

// Draws `text` with the top-left corner of its box at (x, y) and returns that box. Lines of a
// multi-line text are aligned within the box as `align` says.
TextBounds DrawText(Image* image, const std::string& text, int x, int y, Rgb color, int scale = 1,
                    TextAlign align = TextAlign::kLeft);
// Draws `text` so that its box is horizontally placed relative to `anchor_x` (left edge, centre or
// right edge, as `align` says) with its top at y.
TextBounds DrawTextAnchored(Image* image, const std::string& text, int anchor_x, int y, Rgb color,
                            int scale, TextAlign align);
// Draws `text` rotated by 90 degrees counter-clockwise (it reads bottom to top, as y-axis labels
// do) with the top-left corner of the rotated box at (x, y); the box is TextHeight wide and
// TextWidth tall.
TextBounds DrawTextVertical(Image* image, const std::string& text, int x, int y, Rgb color,
                            int scale = 1);

// `text` (single line) if it fits in max_width pixels at `scale`, else its longest prefix that
// fits followed by "..", or "" when not even that fits.
std::string FitText(const std::string& text, int max_width, int scale = 1);

}  // namespace caoa
