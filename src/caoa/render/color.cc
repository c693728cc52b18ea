#include "caoa/render/color.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <ostream>

namespace caoa {
namespace {

uint8_t UnitToByte(float value) {
  if (!(value > 0.0f)) return 0;  // Also catches NaN.
  if (value >= 1.0f) return 255;
  return static_cast<uint8_t>(std::lround(value * 255.0f));
}

float Clamp01(float t) { return std::isnan(t) ? 0.0f : std::clamp(t, 0.0f, 1.0f); }

uint8_t MixByte(uint8_t a, uint8_t b, float t) {
  return static_cast<uint8_t>(std::lround(a + (static_cast<float>(b) - a) * t));
}

}  // namespace

std::ostream& operator<<(std::ostream& out, Rgb color) {
  return out << "rgb(" << int{color.r} << ", " << int{color.g} << ", " << int{color.b} << ")";
}

Rgb RgbFromUnit(float red, float green, float blue) {
  return Rgb(UnitToByte(red), UnitToByte(green), UnitToByte(blue));
}

Rgb Mix(Rgb a, Rgb b, float t) {
  t = Clamp01(t);
  return Rgb(MixByte(a.r, b.r, t), MixByte(a.g, b.g, t), MixByte(a.b, b.b, t));
}

Rgb PaletteColor(int index) {
  static constexpr std::array<Rgb, kPaletteSize> kPalette = {
      Rgb(0, 114, 189),   Rgb(230, 97, 1),    Rgb(52, 160, 64),   Rgb(204, 34, 51),
      Rgb(125, 80, 180),  Rgb(140, 86, 60),   Rgb(222, 100, 175), Rgb(100, 100, 100),
      Rgb(175, 175, 20),  Rgb(20, 175, 200),  Rgb(125, 180, 235), Rgb(250, 175, 100),
      Rgb(150, 220, 130), Rgb(250, 145, 145), Rgb(195, 170, 225), Rgb(205, 160, 135),
      Rgb(245, 185, 220), Rgb(185, 185, 185), Rgb(220, 220, 120), Rgb(150, 220, 235),
  };
  const int wrapped = ((index % kPaletteSize) + kPaletteSize) % kPaletteSize;
  return kPalette[wrapped];
}

Rgb ViridisColor(float t) {
  // Anchor colours at t = 0, 1/8, ..., 1, linearly interpolated between.
  static constexpr std::array<Rgb, 9> kAnchors = {
      Rgb(68, 1, 84),    Rgb(71, 45, 123), Rgb(59, 82, 139),  Rgb(44, 114, 142), Rgb(33, 145, 140),
      Rgb(40, 174, 128), Rgb(94, 201, 98), Rgb(173, 220, 48), Rgb(253, 231, 37),
  };
  const float position = Clamp01(t) * (kAnchors.size() - 1);
  const int lower = std::min(static_cast<int>(position), static_cast<int>(kAnchors.size()) - 2);
  return Mix(kAnchors[lower], kAnchors[lower + 1], position - lower);
}

}  // namespace caoa
