#include "caoa/render/image.h"

#include <gtest/gtest.h>

#include <set>
#include <tuple>

#include "caoa/render/color.h"
#include "caoa/render/font.h"
#include "caoa/render/montage.h"
#include "caoa/testing/testing.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/random.h"

namespace caoa {
namespace {

Image RandomImage(int width, int height, uint64_t seed) {
  Rng rng(seed);
  Image image(width, height);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      image(x, y) = Rgb(static_cast<uint8_t>(rng.UniformInt(0, 255)),
                        static_cast<uint8_t>(rng.UniformInt(0, 255)),
                        static_cast<uint8_t>(rng.UniformInt(0, 255)));
    }
  }
  return image;
}

int Luma(Rgb color) { return 299 * color.r + 587 * color.g + 114 * color.b; }

TEST(Color, FromUnitClampsAndRounds) {
  EXPECT_EQ(RgbFromUnit(0.0f, 0.5f, 1.0f), Rgb(0, 128, 255));
  EXPECT_EQ(RgbFromUnit(-1.0f, 2.0f, std::nanf("")), Rgb(0, 255, 0));
  EXPECT_EQ(Mix(Rgb(0, 0, 0), Rgb(200, 100, 50), 0.5f), Rgb(100, 50, 25));
  EXPECT_EQ(Mix(Rgb(10, 20, 30), Rgb(200, 100, 50), 7.0f), Rgb(200, 100, 50));
}

TEST(Color, PaletteIsDistinctAndWraps) {
  std::set<std::tuple<int, int, int>> seen;
  for (int i = 0; i < kPaletteSize; ++i) {
    const Rgb color = PaletteColor(i);
    seen.insert({color.r, color.g, color.b});
    // Well separated from white, so every colour shows on a white figure.
    EXPECT_LT(Luma(color), 235 * 1000) << i;
  }
  EXPECT_EQ(seen.size(), static_cast<size_t>(kPaletteSize));
  EXPECT_EQ(PaletteColor(kPaletteSize + 3), PaletteColor(3));
  EXPECT_EQ(PaletteColor(-1), PaletteColor(kPaletteSize - 1));
}

TEST(Color, ViridisIsMonotoneInLightness) {
  EXPECT_EQ(ViridisColor(-5.0f), ViridisColor(0.0f));
  EXPECT_EQ(ViridisColor(7.0f), ViridisColor(1.0f));
  EXPECT_EQ(ViridisColor(std::nanf("")), ViridisColor(0.0f));
  int previous = -1;
  for (int i = 0; i <= 100; ++i) {
    const int luma = Luma(ViridisColor(i / 100.0f));
    EXPECT_GE(luma, previous) << i;
    previous = luma;
  }
  EXPECT_GT(Luma(ViridisColor(1.0f)), 4 * Luma(ViridisColor(0.0f)));
}

TEST(Image, AccessFillBlendAndClipping) {
  Image image(4, 3, Rgb(1, 2, 3));
  EXPECT_EQ(image.width(), 4);
  EXPECT_EQ(image.height(), 3);
  EXPECT_EQ(image.At(3, 2), Rgb(1, 2, 3));
  EXPECT_THROW(image.At(4, 0), Error);
  EXPECT_THROW(image.At(0, -1), Error);
  EXPECT_THROW(Image(-1, 3), Error);
  image.Set(-1, 0, colors::kRed);  // Ignored.
  image.Set(1, 1, colors::kRed);
  EXPECT_EQ(image.At(1, 1), colors::kRed);
  EXPECT_EQ(CountPixelsNotEqual(image, Rgb(1, 2, 3)), 1);
  image.Fill(Rgb(0, 0, 0));
  image.Blend(2, 2, Rgb(200, 100, 50), 0.5f);
  EXPECT_EQ(image.At(2, 2), Rgb(100, 50, 25));
  image.Blend(2, 2, Rgb(9, 9, 9), 0.0f);
  EXPECT_EQ(image.At(2, 2), Rgb(100, 50, 25));
  image.Blend(9, 9, Rgb(9, 9, 9), 1.0f);  // Outside: ignored.
}

TEST(Image, PasteCropAndDownsample) {
  Image canvas(5, 5, colors::kWhite);
  const Image patch(3, 2, colors::kBlack);
  canvas.Paste(patch, 3, 4);  // Only a 2 x 1 part lands inside.
  EXPECT_EQ(CountPixelsNotEqual(canvas, colors::kWhite), 2);
  EXPECT_EQ(canvas.At(4, 4), colors::kBlack);
  const Image crop = canvas.Cropped(3, 3, 10, 10);
  EXPECT_EQ(crop.width(), 2);
  EXPECT_EQ(crop.height(), 2);
  EXPECT_EQ(crop.At(1, 1), colors::kBlack);
  EXPECT_EQ(crop.At(0, 0), colors::kWhite);
  EXPECT_TRUE(canvas.Cropped(7, 7, 2, 2).empty());

  Image fine(4, 2, Rgb(0, 0, 0));
  fine(0, 0) = Rgb(255, 255, 255);
  fine(1, 1) = Rgb(255, 255, 255);
  const Image coarse = fine.Downsampled(2);
  EXPECT_EQ(coarse.width(), 2);
  EXPECT_EQ(coarse.height(), 1);
  EXPECT_EQ(coarse.At(0, 0), Rgb(128, 128, 128));  // (255 + 255) / 4 rounded.
  EXPECT_EQ(coarse.At(1, 0), Rgb(0, 0, 0));
}

TEST(Png, RoundTripIsExactAndAtomic) {
  ScopedTempDir dir;
  const Image image = RandomImage(37, 23, 7);
  const std::string path = dir.File("random.png");
  WritePng(path, image);
  EXPECT_EQ(ReadPng(path), image);
  // Only the final file is left: the temporary was renamed onto it.
  EXPECT_EQ(ListFiles(dir.path()), std::vector<std::string>{path});
  // Overwriting replaces the file.
  const Image other = RandomImage(5, 9, 8);
  WritePng(path, other);
  EXPECT_EQ(ReadPng(path), other);
  EXPECT_EQ(ListFiles(dir.path()).size(), 1u);
  EXPECT_EQ(DecodePng(EncodePng(image)), image);
}

TEST(Png, ErrorsAreInputErrors) {
  ScopedTempDir dir;
  const Image image(2, 2);
  EXPECT_THROW(WritePng(dir.File("missing/folder/out.png"), image), InputError);
  EXPECT_THROW(ReadPng(dir.File("absent.png")), InputError);
  WriteTestFile(dir.File("garbage.png"), "definitely not a png file");
  EXPECT_THROW(ReadPng(dir.File("garbage.png")), InputError);
  const std::string bytes = EncodePng(RandomImage(20, 20, 1));
  EXPECT_THROW(DecodePng(bytes.substr(0, bytes.size() / 2), "half.png"), InputError);
  EXPECT_THROW(EncodePng(Image()), Error);
}

TEST(Montage, SizeFollowsLayout) {
  const std::vector<Image> images = {Image(40, 30, colors::kRed), Image(20, 50, colors::kBlue),
                                     Image(10, 10, colors::kGreen)};
  MontageOptions options;
  options.padding = 4;
  const Image row = Compose(images, {}, options);
  EXPECT_EQ(row.width(), 3 * 40 + 4 * 4);
  EXPECT_EQ(row.height(), 50 + 2 * 4);

  options.columns = 2;
  options.title = "Title";
  const Image grid = Compose(images, {"red", "", "green"}, options);
  const int caption_height = LineHeight(options.caption_scale) + options.padding / 2;
  const int title_height = LineHeight(options.title_scale) + options.padding;
  EXPECT_EQ(grid.width(), 2 * 40 + 3 * 4);
  EXPECT_EQ(grid.height(), title_height + 2 * (caption_height + 50) + 3 * 4);
  // The first image is centred in the first cell, below the title and caption.
  const int cell_top = title_height + 4 + caption_height;
  EXPECT_EQ(grid.At(4, cell_top + 10), colors::kRed);
  EXPECT_EQ(grid.At(4 + 39, cell_top + 10 + 29), colors::kRed);
  EXPECT_EQ(grid.At(4, cell_top + 9), colors::kWhite);
  // The third image starts the second row.
  const int second_row_top = cell_top + 50 + 4 + caption_height;
  EXPECT_EQ(grid.At(4 + 15, second_row_top + 20), colors::kGreen);
  // Captions and title are drawn in the text colour.
  EXPECT_GT(CountPixelsNotEqual(grid.Cropped(0, 0, grid.width(), cell_top), colors::kWhite), 50);

  EXPECT_THROW(Compose({}, {}), Error);
  EXPECT_THROW(Compose(images, {"a", "b", "c", "d"}), Error);
}

}  // namespace
}  // namespace caoa
