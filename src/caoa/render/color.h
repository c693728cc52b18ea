// 8-bit RGB colours, a fixed categorical palette and a perceptual colour map for figures.
#pragma once

#include <cstdint>
#include <iosfwd>

namespace caoa {

struct Rgb {
  uint8_t r = 0;
  uint8_t g = 0;
  uint8_t b = 0;

  constexpr Rgb() = default;
  constexpr Rgb(uint8_t red, uint8_t green, uint8_t blue) : r(red), g(green), b(blue) {}
  friend constexpr bool operator==(Rgb x, Rgb y) { return x.r == y.r && x.g == y.g && x.b == y.b; }
  friend constexpr bool operator!=(Rgb x, Rgb y) { return !(x == y); }
};
static_assert(sizeof(Rgb) == 3, "Image stores packed RGB8 pixels");

// Prints "rgb(r, g, b)" (also used by GoogleTest to print failures).
std::ostream& operator<<(std::ostream& out, Rgb color);

namespace colors {
constexpr Rgb kWhite(255, 255, 255);
constexpr Rgb kBlack(0, 0, 0);
constexpr Rgb kGray(128, 128, 128);
constexpr Rgb kLightGray(220, 220, 220);
constexpr Rgb kDarkGray(64, 64, 64);
constexpr Rgb kRed(220, 40, 40);
constexpr Rgb kGreen(40, 170, 60);
constexpr Rgb kBlue(40, 90, 220);
constexpr Rgb kYellow(240, 200, 30);
}  // namespace colors

// From components in [0, 1] (clamped; NaN becomes 0), rounded to the nearest 8-bit value.
Rgb RgbFromUnit(float red, float green, float blue);
// (1 - t) * a + t * b per channel, t clamped to [0, 1].
Rgb Mix(Rgb a, Rgb b, float t);

// Number of colours in the categorical palette.
constexpr int kPaletteSize = 20;
// Colour `index` of a categorical palette of 20 well-separated colours: the first ten are strong,
// the next ten lighter companions of them. Indices wrap around (negative ones too), so any class
// or series id can be passed directly.
Rgb PaletteColor(int index);

// A viridis-like sequential colour map (dark purple -> blue -> teal -> green -> yellow), monotone
// in lightness, so it reads correctly in greyscale too. `t` is clamped to [0, 1]; NaN maps to 0.
Rgb ViridisColor(float t);

}  // namespace caoa
