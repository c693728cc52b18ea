#include "caoa/render/draw.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <vector>

#include "caoa/render/font.h"
#include "caoa/render/image.h"

namespace caoa {
namespace {

// Sum over pixels of how far each moved from white towards black, in units of full pixels.
double DarkCoverage(const Image& image) {
  double total = 0.0;
  for (Rgb pixel : image.pixels()) total += (255 - pixel.g) / 255.0;
  return total;
}

// Every pixel that differs from the background lies inside `bounds`.
void ExpectDrawnOnlyInside(const Image& image, const TextBounds& bounds, Rgb background) {
  for (int y = 0; y < image.height(); ++y) {
    for (int x = 0; x < image.width(); ++x) {
      if (image(x, y) == background) continue;
      EXPECT_TRUE(x >= bounds.x && x < bounds.x + bounds.width && y >= bounds.y &&
                  y < bounds.y + bounds.height)
          << "pixel (" << x << ", " << y << ") outside the reported bounds";
    }
  }
}

TEST(Draw, FillRectIsExactAndClipped) {
  Image image(10, 10);
  FillRect(&image, 2, 3, 4, 5, colors::kBlack);
  EXPECT_EQ(CountPixelsNotEqual(image, colors::kWhite), 20);
  EXPECT_EQ(image.At(2, 3), colors::kBlack);
  EXPECT_EQ(image.At(5, 7), colors::kBlack);
  EXPECT_EQ(image.At(6, 7), colors::kWhite);
  FillRect(&image, -5, -5, 100, 6, colors::kRed);  // Rows 0..0 over the full width.
  EXPECT_EQ(CountPixelsNotEqual(image, colors::kWhite), 20 + 10);
}

TEST(Draw, DrawRectOutline) {
  Image image(10, 10);
  DrawRect(&image, 1, 1, 6, 4, colors::kBlack);
  EXPECT_EQ(CountPixelsNotEqual(image, colors::kWhite), 2 * 6 + 2 * 2);
  EXPECT_EQ(image.At(3, 2), colors::kWhite);  // Inside stays empty.
  Image thick(10, 10);
  DrawRect(&thick, 0, 0, 10, 10, colors::kBlack, 2);
  EXPECT_EQ(CountPixelsNotEqual(thick, colors::kWhite), 100 - 36);
}

TEST(Draw, HorizontalLineThroughPixelCentresIsOnePixelWide) {
  Image image(20, 9);
  DrawLine(&image, 2.5f, 4.5f, 15.5f, 4.5f, colors::kBlack, 1.0f);
  for (int x = 0; x < 20; ++x) {
    for (int y = 0; y < 9; ++y) {
      const bool on_line = y == 4 && x >= 2 && x <= 15;
      if (on_line) {
        EXPECT_EQ(image.At(x, y), colors::kBlack) << x;
      } else if (y != 4) {
        EXPECT_EQ(image.At(x, y), colors::kWhite) << x << "," << y;
      }
    }
  }
}

TEST(Draw, ThickDiagonalLineHasTheRightAreaAndNoGaps) {
  Image image(60, 60);
  DrawLine(&image, 10.0f, 10.0f, 50.0f, 40.0f, colors::kBlack, 3.0f);
  const double length = std::hypot(40.0, 30.0);
  // A stroke with round caps covers length x thickness + the area of one disc.
  EXPECT_NEAR(DarkCoverage(image), length * 3.0 + M_PI * 1.5 * 1.5, 0.05 * length * 3.0);
  for (int x = 11; x < 50; ++x) {
    bool column_drawn = false;
    for (int y = 0; y < 60; ++y) column_drawn |= image.At(x, y) == colors::kBlack;
    EXPECT_TRUE(column_drawn) << x;
  }
}

TEST(Draw, SteepAndOffImageLines) {
  Image image(30, 30);
  DrawLine(&image, 5.5f, 1.5f, 6.5f, 28.5f, colors::kBlack, 1.0f);
  for (int y = 2; y < 28; ++y) {
    bool row_drawn = false;
    for (int x = 0; x < 30; ++x) row_drawn |= image.At(x, y) != colors::kWhite;
    EXPECT_TRUE(row_drawn) << y;
  }
  Image empty(30, 30);
  DrawLine(&empty, -1e9f, -50.0f, 1e9f, -50.0f, colors::kBlack, 2.0f);
  DrawLine(&empty, std::nanf(""), 0.0f, 10.0f, 10.0f, colors::kBlack);  // Ignored.
  FillDisc(&empty, std::nanf(""), 3.0f, 2.0f, colors::kBlack);          // Ignored.
  EXPECT_EQ(CountPixelsNotEqual(empty, colors::kWhite), 0);
  // Far-away ends are clipped exactly: this crosses the image along row 15.
  DrawLine(&empty, -1e6f, 15.5f, 1e6f, 15.5f, colors::kBlack, 1.0f);
  EXPECT_EQ(CountPixelsNotEqual(empty, colors::kWhite), 30);
  EXPECT_EQ(empty.At(0, 15), colors::kBlack);
  EXPECT_EQ(empty.At(29, 15), colors::kBlack);
}

TEST(Draw, DiscAndCircle) {
  Image disc(40, 40);
  FillDisc(&disc, 20.0f, 20.0f, 8.0f, colors::kBlack);
  EXPECT_NEAR(DarkCoverage(disc), M_PI * 64.0, 2.0);
  EXPECT_EQ(disc.At(20, 20), colors::kBlack);
  EXPECT_EQ(disc.At(20, 30), colors::kWhite);

  Image ring(40, 40);
  DrawCircle(&ring, 20.0f, 20.0f, 10.0f, colors::kBlack, 2.0f);
  EXPECT_EQ(ring.At(20, 20), colors::kWhite);
  EXPECT_EQ(ring.At(29, 20), colors::kBlack);  // Centre 9.51 from the middle.
  EXPECT_EQ(ring.At(20, 10), colors::kBlack);
  EXPECT_NEAR(DarkCoverage(ring), 2.0 * M_PI * 10.0 * 2.0, 3.0);
}

TEST(Font, GlyphTableIsCompleteAndDistinct) {
  std::map<std::vector<bool>, char> seen;
  for (int code = 33; code <= 126; ++code) {
    std::vector<bool> bits;
    for (int row = 0; row < kGlyphRows; ++row) {
      for (int column = 0; column < kGlyphColumns; ++column) {
        bits.push_back(GlyphPixel(static_cast<char>(code), column, row));
      }
    }
    EXPECT_NE(std::count(bits.begin(), bits.end(), true), 0) << static_cast<char>(code);
    const auto [it, inserted] = seen.emplace(bits, static_cast<char>(code));
    EXPECT_TRUE(inserted) << "'" << static_cast<char>(code) << "' looks like '" << it->second
                          << "'";
  }
  for (int row = 0; row < kGlyphRows; ++row) {
    for (int column = 0; column < kGlyphColumns; ++column)
      EXPECT_FALSE(GlyphPixel(' ', column, row));
  }
}

TEST(Font, DescendersOnlyWhereExpected) {
  const auto uses_descender = [](char c) {
    for (int row = 7; row < kGlyphRows; ++row) {
      for (int column = 0; column < kGlyphColumns; ++column) {
        if (GlyphPixel(c, column, row)) return true;
      }
    }
    return false;
  };
  for (char c : std::string("gjpqy,;_")) EXPECT_TRUE(uses_descender(c)) << c;
  for (char c : std::string("AZaz09x.:")) EXPECT_FALSE(uses_descender(c)) << c;
  // Characters outside ASCII 32..126 draw as '?'.
  EXPECT_EQ(GlyphPixel('\x01', 1, 0), GlyphPixel('?', 1, 0));
  EXPECT_EQ(GlyphPixel('\xe9', 4, 1), GlyphPixel('?', 4, 1));
}

TEST(Font, MeasureText) {
  EXPECT_EQ(TextWidth("", 3), 0);
  EXPECT_EQ(TextHeight("", 3), 0);
  EXPECT_EQ(TextWidth("abc", 1), 17);
  EXPECT_EQ(TextWidth("abc", 2), 34);
  EXPECT_EQ(TextHeight("abc", 2), 18);
  EXPECT_EQ(TextWidth("ab\nlonger", 1), 35);
  EXPECT_EQ(TextHeight("ab\nlonger", 1), kLineAdvance + kGlyphRows);
}

TEST(Font, TextDrawsPixelsInsideItsBounds) {
  for (int scale : {1, 2, 3}) {
    for (const std::string& text :
         {std::string("Hello, world! 0.87"), std::string("gjpqy|{}"), std::string("two\nlines_")}) {
      Image image(300, 120);
      const TextBounds bounds = DrawText(&image, text, 7, 5, colors::kBlack, scale);
      EXPECT_EQ(bounds.width, TextWidth(text, scale));
      EXPECT_EQ(bounds.height, TextHeight(text, scale));
      EXPECT_GT(CountPixelsNotEqual(image, colors::kWhite), 10 * scale * scale);
      ExpectDrawnOnlyInside(image, bounds, colors::kWhite);
    }
  }
}

TEST(Font, TextTouchesAllSidesOfItsBounds) {
  // 'M' fills the first column and the top row, 'g' the bottom descender row, 'y' the last column.
  Image image(100, 40);
  const TextBounds bounds = DrawText(&image, "Mgy", 3, 4, colors::kBlack, 2);
  bool left = false, right = false, top = false, bottom = false;
  for (int y = 0; y < image.height(); ++y) {
    for (int x = 0; x < image.width(); ++x) {
      if (image(x, y) == colors::kWhite) continue;
      left |= x == bounds.x;
      right |= x == bounds.x + bounds.width - 1;
      top |= y == bounds.y;
      bottom |= y == bounds.y + bounds.height - 1;
    }
  }
  EXPECT_TRUE(left);
  EXPECT_TRUE(right);
  EXPECT_TRUE(top);
  EXPECT_TRUE(bottom);
}

TEST(Font, AnchoredAndVerticalText) {
  Image image(200, 200);
  const TextBounds right =
      DrawTextAnchored(&image, "right", 150, 10, colors::kBlack, 2, TextAlign::kRight);
  EXPECT_EQ(right.x + right.width, 150);
  const TextBounds centred =
      DrawTextAnchored(&image, "mid", 100, 40, colors::kBlack, 1, TextAlign::kCenter);
  EXPECT_NEAR(centred.x + centred.width / 2.0, 100.0, 1.0);

  Image vertical(60, 200);
  const TextBounds box = DrawTextVertical(&vertical, "Ly", 10, 20, colors::kBlack, 2);
  EXPECT_EQ(box.width, TextHeight("Ly", 2));
  EXPECT_EQ(box.height, TextWidth("Ly", 2));
  ExpectDrawnOnlyInside(vertical, box, colors::kWhite);
  // Reading upwards, "L" (the first letter) fills the lower half of the box and "y" the upper.
  int lower_half = 0, upper_half = 0;
  for (int y = box.y; y < box.y + box.height; ++y) {
    for (int x = box.x; x < box.x + box.width; ++x) {
      if (vertical(x, y) == colors::kWhite) continue;
      (y >= box.y + box.height / 2 ? lower_half : upper_half) += 1;
    }
  }
  const int l_pixels = 11 * 4, y_pixels = 16 * 4;  // Set cells of 'L' and 'y' at scale 2.
  EXPECT_EQ(lower_half, l_pixels);
  EXPECT_EQ(upper_half, y_pixels);
}

TEST(Font, FitTextShortens) {
  EXPECT_EQ(FitText("short", 100, 1), "short");
  const std::string fitted = FitText("a rather long caption", 60, 1);
  EXPECT_LE(TextWidth(fitted, 1), 60);
  EXPECT_EQ(fitted.substr(fitted.size() - 2), "..");
  EXPECT_EQ(fitted, "a rather..");
  EXPECT_EQ(FitText("abc", 5, 1), "");
}

}  // namespace
}  // namespace caoa
