#include "caoa/render/font.h"

#include <algorithm>
#include <array>
#include <cstring>
#include <vector>

#include "caoa/render/image.h"
#include "caoa/util/check.h"

namespace caoa {
namespace {

constexpr int kFirstChar = 32;
constexpr int kLastChar = 126;
constexpr int kNumGlyphs = kLastChar - kFirstChar + 1;

// One glyph drawn as rows of '#' (set) and '.' (clear), top row first; rows left out are clear.
// Rows 0-6 hold capitals and digits, lower case x-height is rows 2-6, descenders use rows 7-8.
struct GlyphArt {
  char code;
  const char* rows[kGlyphRows];
};

// clang-format off
constexpr GlyphArt kGlyphArt[kNumGlyphs] = {
  {' ', {}},
  {'!', {"..#..", "..#..", "..#..", "..#..", "..#..", ".....", "..#.."}},
  {'"', {".#.#.", ".#.#.", ".#.#."}},
  {'#', {".#.#.", ".#.#.", "#####", ".#.#.", "#####", ".#.#.", ".#.#."}},
  {'$', {"..#..", ".####", "#.#..", ".###.", "..#.#", "####.", "..#.."}},
  {'%', {"##...", "##..#", "...#.", "..#..", ".#...", "#..##", "...##"}},
  {'&', {".##..", "#..#.", "#.#..", ".#...", "#.#.#", "#..#.", ".##.#"}},
  {'\'', {"..#..", "..#..", ".#..."}},
  {'(', {"...#.", "..#..", ".#...", ".#...", ".#...", "..#..", "...#."}},
  {')', {".#...", "..#..", "...#.", "...#.", "...#.", "..#..", ".#..."}},
  {'*', {".....", "..#..", "#.#.#", ".###.", "#.#.#", "..#..", "....."}},
  {'+', {".....", "..#..", "..#..", "#####", "..#..", "..#..", "....."}},
  {',', {".....", ".....", ".....", ".....", ".....", ".##..", ".##..", "..#..", ".#..."}},
  {'-', {".....", ".....", ".....", "#####", ".....", ".....", "....."}},
  {'.', {".....", ".....", ".....", ".....", ".....", ".##..", ".##.."}},
  {'/', {".....", "....#", "...#.", "..#..", ".#...", "#....", "....."}},
  {'0', {".###.", "#...#", "#..##", "#.#.#", "##..#", "#...#", ".###."}},
  {'1', {"..#..", ".##..", "..#..", "..#..", "..#..", "..#..", ".###."}},
  {'2', {".###.", "#...#", "....#", "...#.", "..#..", ".#...", "#####"}},
  {'3', {"#####", "...#.", "..#..", "...#.", "....#", "#...#", ".###."}},
  {'4', {"...#.", "..##.", ".#.#.", "#..#.", "#####", "...#.", "...#."}},
  {'5', {"#####", "#....", "####.", "....#", "....#", "#...#", ".###."}},
  {'6', {"..##.", ".#...", "#....", "####.", "#...#", "#...#", ".###."}},
  {'7', {"#####", "....#", "...#.", "..#..", ".#...", ".#...", ".#..."}},
  {'8', {".###.", "#...#", "#...#", ".###.", "#...#", "#...#", ".###."}},
  {'9', {".###.", "#...#", "#...#", ".####", "....#", "...#.", ".##.."}},
  {':', {".....", ".##..", ".##..", ".....", ".##..", ".##..", "....."}},
  {';', {".....", ".##..", ".##..", ".....", ".##..", ".##..", "..#..", ".#..."}},
  {'<', {"...#.", "..#..", ".#...", "#....", ".#...", "..#..", "...#."}},
  {'=', {".....", ".....", "#####", ".....", "#####", ".....", "....."}},
  {'>', {".#...", "..#..", "...#.", "....#", "...#.", "..#..", ".#..."}},
  {'?', {".###.", "#...#", "....#", "...#.", "..#..", ".....", "..#.."}},
  {'@', {".###.", "#...#", "#.###", "#.#.#", "#.###", "#....", ".####"}},
  {'A', {".###.", "#...#", "#...#", "#####", "#...#", "#...#", "#...#"}},
  {'B', {"####.", "#...#", "#...#", "####.", "#...#", "#...#", "####."}},
  {'C', {".###.", "#...#", "#....", "#....", "#....", "#...#", ".###."}},
  {'D', {"###..", "#..#.", "#...#", "#...#", "#...#", "#..#.", "###.."}},
  {'E', {"#####", "#....", "#....", "####.", "#....", "#....", "#####"}},
  {'F', {"#####", "#....", "#....", "####.", "#....", "#....", "#...."}},
  {'G', {".###.", "#...#", "#....", "#.###", "#...#", "#...#", ".####"}},
  {'H', {"#...#", "#...#", "#...#", "#####", "#...#", "#...#", "#...#"}},
  {'I', {".###.", "..#..", "..#..", "..#..", "..#..", "..#..", ".###."}},
  {'J', {"..###", "...#.", "...#.", "...#.", "...#.", "#..#.", ".##.."}},
  {'K', {"#...#", "#..#.", "#.#..", "##...", "#.#..", "#..#.", "#...#"}},
  {'L', {"#....", "#....", "#....", "#....", "#....", "#....", "#####"}},
  {'M', {"#...#", "##.##", "#.#.#", "#.#.#", "#...#", "#...#", "#...#"}},
  {'N', {"#...#", "#...#", "##..#", "#.#.#", "#..##", "#...#", "#...#"}},
  {'O', {".###.", "#...#", "#...#", "#...#", "#...#", "#...#", ".###."}},
  {'P', {"####.", "#...#", "#...#", "####.", "#....", "#....", "#...."}},
  {'Q', {".###.", "#...#", "#...#", "#...#", "#.#.#", "#..#.", ".##.#"}},
  {'R', {"####.", "#...#", "#...#", "####.", "#.#..", "#..#.", "#...#"}},
  {'S', {".####", "#....", "#....", ".###.", "....#", "....#", "####."}},
  {'T', {"#####", "..#..", "..#..", "..#..", "..#..", "..#..", "..#.."}},
  {'U', {"#...#", "#...#", "#...#", "#...#", "#...#", "#...#", ".###."}},
  {'V', {"#...#", "#...#", "#...#", "#...#", "#...#", ".#.#.", "..#.."}},
  {'W', {"#...#", "#...#", "#...#", "#.#.#", "#.#.#", "#.#.#", ".#.#."}},
  {'X', {"#...#", "#...#", ".#.#.", "..#..", ".#.#.", "#...#", "#...#"}},
  {'Y', {"#...#", "#...#", ".#.#.", "..#..", "..#..", "..#..", "..#.."}},
  {'Z', {"#####", "....#", "...#.", "..#..", ".#...", "#....", "#####"}},
  {'[', {".###.", ".#...", ".#...", ".#...", ".#...", ".#...", ".###."}},
  {'\\', {".....", "#....", ".#...", "..#..", "...#.", "....#", "....."}},
  {']', {".###.", "...#.", "...#.", "...#.", "...#.", "...#.", ".###."}},
  {'^', {"..#..", ".#.#.", "#...#"}},
  {'_', {".....", ".....", ".....", ".....", ".....", ".....", ".....", "#####"}},
  {'`', {".#...", "..#..", "...#."}},
  {'a', {".....", ".....", ".###.", "....#", ".####", "#...#", ".####"}},
  {'b', {"#....", "#....", "#.##.", "##..#", "#...#", "#...#", "####."}},
  {'c', {".....", ".....", ".###.", "#....", "#....", "#...#", ".###."}},
  {'d', {"....#", "....#", ".##.#", "#..##", "#...#", "#...#", ".####"}},
  {'e', {".....", ".....", ".###.", "#...#", "#####", "#....", ".###."}},
  {'f', {"..##.", ".#..#", ".#...", "###..", ".#...", ".#...", ".#..."}},
  {'g', {".....", ".....", ".####", "#...#", "#...#", "#...#", ".####", "....#", ".###."}},
  {'h', {"#....", "#....", "#.##.", "##..#", "#...#", "#...#", "#...#"}},
  {'i', {"..#..", ".....", ".##..", "..#..", "..#..", "..#..", ".###."}},
  {'j', {"...#.", ".....", "..##.", "...#.", "...#.", "...#.", "...#.", "#..#.", ".##.."}},
  {'k', {"#....", "#....", "#..#.", "#.#..", "##...", "#.#..", "#..#."}},
  {'l', {".##..", "..#..", "..#..", "..#..", "..#..", "..#..", ".###."}},
  {'m', {".....", ".....", "##.#.", "#.#.#", "#.#.#", "#...#", "#...#"}},
  {'n', {".....", ".....", "#.##.", "##..#", "#...#", "#...#", "#...#"}},
  {'o', {".....", ".....", ".###.", "#...#", "#...#", "#...#", ".###."}},
  {'p', {".....", ".....", "####.", "#...#", "#...#", "#...#", "####.", "#....", "#...."}},
  {'q', {".....", ".....", ".####", "#...#", "#...#", "#...#", ".####", "....#", "....#"}},
  {'r', {".....", ".....", "#.##.", "##..#", "#....", "#....", "#...."}},
  {'s', {".....", ".....", ".####", "#....", ".###.", "....#", "####."}},
  {'t', {".#...", ".#...", "###..", ".#...", ".#...", ".#..#", "..##."}},
  {'u', {".....", ".....", "#...#", "#...#", "#...#", "#..##", ".##.#"}},
  {'v', {".....", ".....", "#...#", "#...#", "#...#", ".#.#.", "..#.."}},
  {'w', {".....", ".....", "#...#", "#...#", "#.#.#", "#.#.#", ".#.#."}},
  {'x', {".....", ".....", "#...#", ".#.#.", "..#..", ".#.#.", "#...#"}},
  {'y', {".....", ".....", "#...#", "#...#", "#...#", "#...#", ".####", "....#", ".###."}},
  {'z', {".....", ".....", "#####", "...#.", "..#..", ".#...", "#####"}},
  {'{', {"...##", "..#..", "..#..", ".#...", "..#..", "..#..", "...##"}},
  {'|', {"..#..", "..#..", "..#..", "..#..", "..#..", "..#..", "..#.."}},
  {'}', {"##...", "..#..", "..#..", "...#.", "..#..", "..#..", "##..."}},
  {'~', {".....", ".....", ".#...", "#.#.#", "...#.", ".....", "....."}},
};
// clang-format on

// Row bit masks (bit c = column c) of every glyph, parsed and validated once from kGlyphArt.
using GlyphMasks = std::array<std::array<uint8_t, kGlyphRows>, kNumGlyphs>;

GlyphMasks ParseGlyphArt() {
  GlyphMasks masks{};
  for (int index = 0; index < kNumGlyphs; ++index) {
    const GlyphArt& art = kGlyphArt[index];
    CAOA_CHECK_EQ(static_cast<int>(art.code), kFirstChar + index) << "glyph table out of order";
    for (int row = 0; row < kGlyphRows; ++row) {
      const char* pattern = art.rows[row];
      if (pattern == nullptr) continue;
      CAOA_CHECK_EQ(std::strlen(pattern), static_cast<size_t>(kGlyphColumns))
          << "glyph '" << art.code << "' row " << row;
      for (int column = 0; column < kGlyphColumns; ++column) {
        CAOA_CHECK(pattern[column] == '#' || pattern[column] == '.')
            << "glyph '" << art.code << "' row " << row;
        if (pattern[column] == '#') masks[index][row] |= static_cast<uint8_t>(1u << column);
      }
    }
  }
  return masks;
}

const std::array<uint8_t, kGlyphRows>& GlyphRows(char c) {
  static const GlyphMasks masks = ParseGlyphArt();
  const int code = static_cast<unsigned char>(c);
  const int index =
      (code >= kFirstChar && code <= kLastChar) ? code - kFirstChar : '?' - kFirstChar;
  return masks[index];
}

std::vector<std::string> SplitLines(const std::string& text) {
  std::vector<std::string> lines(1);
  for (char c : text) {
    if (c == '\n') {
      lines.emplace_back();
    } else {
      lines.back().push_back(c == '\t' ? ' ' : c);
    }
  }
  return lines;
}

int LineWidth(size_t characters, int scale) {
  return characters == 0 ? 0 : (static_cast<int>(characters) * kGlyphAdvance - 1) * scale;
}

// Calls set(u, v) for every set font pixel of the text laid out horizontally (u to the right,
// v down, both in output pixels relative to the top-left of the text box).
template <typename SetPixel>
void LayOutText(const std::string& text, int scale, TextAlign align, SetPixel&& set) {
  const std::vector<std::string> lines = SplitLines(text);
  int box_width = 0;
  for (const std::string& line : lines)
    box_width = std::max(box_width, LineWidth(line.size(), scale));
  for (size_t line_index = 0; line_index < lines.size(); ++line_index) {
    const std::string& line = lines[line_index];
    const int slack = box_width - LineWidth(line.size(), scale);
    const int line_u = align == TextAlign::kLeft     ? 0
                       : align == TextAlign::kCenter ? slack / 2
                                                     : slack;
    const int line_v = static_cast<int>(line_index) * kLineAdvance * scale;
    for (size_t i = 0; i < line.size(); ++i) {
      const auto& rows = GlyphRows(line[i]);
      const int glyph_u = line_u + static_cast<int>(i) * kGlyphAdvance * scale;
      for (int row = 0; row < kGlyphRows; ++row) {
        if (rows[row] == 0) continue;
        for (int column = 0; column < kGlyphColumns; ++column) {
          if ((rows[row] & (1u << column)) == 0) continue;
          for (int dv = 0; dv < scale; ++dv) {
            for (int du = 0; du < scale; ++du) {
              set(glyph_u + column * scale + du, line_v + row * scale + dv);
            }
          }
        }
      }
    }
  }
}

}  // namespace

bool GlyphPixel(char c, int column, int row) {
  CAOA_CHECK(column >= 0 && column < kGlyphColumns && row >= 0 && row < kGlyphRows);
  return (GlyphRows(c)[row] & (1u << column)) != 0;
}

int TextWidth(const std::string& text, int scale) {
  CAOA_CHECK_GE(scale, 1);
  int width = 0;
  for (const std::string& line : SplitLines(text))
    width = std::max(width, LineWidth(line.size(), scale));
  return width;
}

int TextHeight(const std::string& text, int scale) {
  CAOA_CHECK_GE(scale, 1);
  if (text.empty()) return 0;
  const int lines = static_cast<int>(SplitLines(text).size());
  return ((lines - 1) * kLineAdvance + kGlyphRows) * scale;
}

TextBounds DrawText(Image* image, const std::string& text, int x, int y, Rgb color, int scale,
                    TextAlign align) {
  CAOA_CHECK(image != nullptr);
  const TextBounds bounds{x, y, TextWidth(text, scale), TextHeight(text, scale)};
  LayOutText(text, scale, align, [&](int u, int v) { image->Set(x + u, y + v, color); });
  return bounds;
}

TextBounds DrawTextAnchored(Image* image, const std::string& text, int anchor_x, int y, Rgb color,
                            int scale, TextAlign align) {
  const int width = TextWidth(text, scale);
  const int x = align == TextAlign::kLeft     ? anchor_x
                : align == TextAlign::kCenter ? anchor_x - width / 2
                                              : anchor_x - width;
  return DrawText(image, text, x, y, color, scale, align);
}

TextBounds DrawTextVertical(Image* image, const std::string& text, int x, int y, Rgb color,
                            int scale) {
  CAOA_CHECK(image != nullptr);
  const int length = TextWidth(text, scale);
  const TextBounds bounds{x, y, TextHeight(text, scale), length};
  // Rotating counter-clockwise sends the text's u axis up and its v axis to the right.
  LayOutText(text, scale, TextAlign::kLeft,
             [&](int u, int v) { image->Set(x + v, y + length - 1 - u, color); });
  return bounds;
}

std::string FitText(const std::string& text, int max_width, int scale) {
  if (TextWidth(text, scale) <= max_width) return text;
  for (size_t keep = text.size(); keep-- > 0;) {
    const std::string candidate = text.substr(0, keep) + "..";
    if (TextWidth(candidate, scale) <= max_width) return candidate;
  }
  return "";
}

}  // namespace caoa
