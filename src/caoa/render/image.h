// An RGB8 raster image with PNG input/output (libpng stays inside image.cc).
#pragma once

#include <string>
#include <vector>

#include "caoa/render/color.h"

namespace caoa {

// Row-major RGB8 pixels, (0, 0) at the top-left. Pixel (x, y) covers [x, x+1) x [y, y+1), so its
// centre is at (x + 0.5, y + 0.5) in the continuous coordinates the drawing functions use.
class Image {
 public:
  // Largest accepted image, in pixels (a 16k x 16k figure); larger sizes throw caoa::Error.
  static constexpr long long kMaxPixels = 1ll << 28;

  Image() = default;
  Image(int width, int height, Rgb fill = colors::kWhite);

  int width() const { return width_; }
  int height() const { return height_; }
  bool empty() const { return pixels_.empty(); }
  bool Contains(int x, int y) const { return x >= 0 && y >= 0 && x < width_ && y < height_; }

  // Unchecked access for hot loops; callers make sure Contains(x, y).
  Rgb& operator()(int x, int y) { return pixels_[static_cast<size_t>(y) * width_ + x]; }
  const Rgb& operator()(int x, int y) const { return pixels_[static_cast<size_t>(y) * width_ + x]; }
  // Checked access: throws caoa::Error outside the image.
  Rgb At(int x, int y) const;

  // Clipped writes: pixels outside the image are ignored, which lets drawing code stay simple.
  void Set(int x, int y, Rgb color) {
    if (Contains(x, y)) (*this)(x, y) = color;
  }
  // Mixes `color` over the pixel with opacity `alpha` in [0, 1] (clamped).
  void Blend(int x, int y, Rgb color, float alpha);
  void Fill(Rgb color);

  const std::vector<Rgb>& pixels() const { return pixels_; }
  Rgb* data() { return pixels_.data(); }
  const Rgb* data() const { return pixels_.data(); }

  // Copies `source` with its top-left corner at (x, y), clipped to this image.
  void Paste(const Image& source, int x, int y);
  // The part of the image inside the given rectangle (clipped; may be empty).
  Image Cropped(int x, int y, int width, int height) const;
  // Averages factor x factor blocks (box filter, rounded); the size becomes floor(size / factor).
  Image Downsampled(int factor) const;

  friend bool operator==(const Image& a, const Image& b) {
    return a.width_ == b.width_ && a.height_ == b.height_ && a.pixels_ == b.pixels_;
  }
  friend bool operator!=(const Image& a, const Image& b) { return !(a == b); }

 private:
  int width_ = 0;
  int height_ = 0;
  std::vector<Rgb> pixels_;
};

// Number of pixels that differ from `color` (handy to check that something was drawn).
long long CountPixelsNotEqual(const Image& image, Rgb color);

// PNG bytes of the image (8-bit RGB, no alpha). Throws caoa::Error for an empty image.
std::string EncodePng(const Image& image);
// Decodes PNG bytes of any colour type / bit depth into RGB8 (alpha composited over white).
// Throws InputError(source_name, reason) on malformed data or an image over Image::kMaxPixels.
Image DecodePng(const std::string& bytes, const std::string& source_name = "");

// Writes the image as a PNG file atomically (temporary file, fsync, rename). Throws InputError
// when the folder does not exist or the write fails.
void WritePng(const std::string& path, const Image& image);
// Reads a PNG file; throws InputError when it is missing or malformed.
Image ReadPng(const std::string& path);

}  // namespace caoa
