#include "caoa/render/image.h"

#include <png.h>

#include <algorithm>
#include <cmath>

#include "caoa/util/check.h"
#include "caoa/util/file.h"

namespace caoa {
namespace {

// Releases a png_image's internal state on every path out of a function.
class PngImageGuard {
 public:
  explicit PngImageGuard(png_image* image) : image_(image) {}
  ~PngImageGuard() { png_image_free(image_); }
  PngImageGuard(const PngImageGuard&) = delete;
  PngImageGuard& operator=(const PngImageGuard&) = delete;

 private:
  png_image* image_;
};

uint8_t BlendByte(uint8_t under, uint8_t over, float alpha) {
  return static_cast<uint8_t>(std::lround(under + (static_cast<float>(over) - under) * alpha));
}

}  // namespace

Image::Image(int width, int height, Rgb fill) : width_(width), height_(height) {
  CAOA_CHECK(width >= 0 && height >= 0) << "image size " << width << "x" << height;
  CAOA_CHECK(static_cast<long long>(width) * height <= kMaxPixels)
      << "image size " << width << "x" << height << " is too large";
  pixels_.assign(static_cast<size_t>(width) * height, fill);
}

Rgb Image::At(int x, int y) const {
  CAOA_CHECK(Contains(x, y)) << "pixel (" << x << ", " << y << ") outside " << width_ << "x"
                             << height_;
  return (*this)(x, y);
}

void Image::Blend(int x, int y, Rgb color, float alpha) {
  if (!Contains(x, y) || !(alpha > 0.0f)) return;
  Rgb& pixel = (*this)(x, y);
  if (alpha >= 1.0f) {
    pixel = color;
    return;
  }
  pixel = Rgb(BlendByte(pixel.r, color.r, alpha), BlendByte(pixel.g, color.g, alpha),
              BlendByte(pixel.b, color.b, alpha));
}

void Image::Fill(Rgb color) { std::fill(pixels_.begin(), pixels_.end(), color); }

void Image::Paste(const Image& source, int x, int y) {
  const int x_begin = std::max(0, x);
  const int x_end = std::min(width_, x + source.width());
  if (x_begin >= x_end) return;
  for (int row = std::max(0, y); row < std::min(height_, y + source.height()); ++row) {
    const Rgb* from = &source(x_begin - x, row - y);
    std::copy(from, from + (x_end - x_begin), &(*this)(x_begin, row));
  }
}

Image Image::Cropped(int x, int y, int width, int height) const {
  const int x_begin = std::clamp(x, 0, width_);
  const int y_begin = std::clamp(y, 0, height_);
  const int x_end = std::clamp(x + std::max(width, 0), x_begin, width_);
  const int y_end = std::clamp(y + std::max(height, 0), y_begin, height_);
  Image out(x_end - x_begin, y_end - y_begin);
  out.Paste(*this, -x_begin, -y_begin);
  return out;
}

Image Image::Downsampled(int factor) const {
  CAOA_CHECK_GE(factor, 1);
  if (factor == 1) return *this;
  Image out(width_ / factor, height_ / factor);
  const int block = factor * factor;
  for (int y = 0; y < out.height(); ++y) {
    for (int x = 0; x < out.width(); ++x) {
      int sum_r = 0, sum_g = 0, sum_b = 0;
      for (int dy = 0; dy < factor; ++dy) {
        const Rgb* row = &(*this)(x * factor, y * factor + dy);
        for (int dx = 0; dx < factor; ++dx) {
          sum_r += row[dx].r;
          sum_g += row[dx].g;
          sum_b += row[dx].b;
        }
      }
      out(x, y) = Rgb(static_cast<uint8_t>((sum_r + block / 2) / block),
                      static_cast<uint8_t>((sum_g + block / 2) / block),
                      static_cast<uint8_t>((sum_b + block / 2) / block));
    }
  }
  return out;
}

long long CountPixelsNotEqual(const Image& image, Rgb color) {
  return std::count_if(image.pixels().begin(), image.pixels().end(),
                       [color](Rgb pixel) { return pixel != color; });
}

std::string EncodePng(const Image& image) {
  CAOA_CHECK(!image.empty()) << "cannot encode an empty image";
  png_image png = {};
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(image.width());
  png.height = static_cast<png_uint_32>(image.height());
  png.format = PNG_FORMAT_RGB;
  PngImageGuard guard(&png);
  std::string bytes(PNG_IMAGE_PNG_SIZE_MAX(png), '\0');
  png_alloc_size_t size = bytes.size();
  const int ok = png_image_write_to_memory(&png, bytes.data(), &size, /*convert_to_8_bit=*/0,
                                           image.data(), /*row_stride=*/0, /*colormap=*/nullptr);
  CAOA_CHECK(ok != 0) << "PNG encoding failed: " << png.message;
  bytes.resize(size);
  return bytes;
}

Image DecodePng(const std::string& bytes, const std::string& source_name) {
  png_image png = {};
  png.version = PNG_IMAGE_VERSION;
  PngImageGuard guard(&png);
  CAOA_CHECK_INPUT(png_image_begin_read_from_memory(&png, bytes.data(), bytes.size()) != 0,
                   source_name, "not a readable PNG: " << png.message);
  CAOA_CHECK_INPUT(static_cast<long long>(png.width) * png.height <= Image::kMaxPixels, source_name,
                   "PNG of " << png.width << "x" << png.height << " is too large");
  png.format = PNG_FORMAT_RGB;
  Image image(static_cast<int>(png.width), static_cast<int>(png.height));
  const png_color white = {255, 255, 255};
  CAOA_CHECK_INPUT(png_image_finish_read(&png, &white, image.data(), /*row_stride=*/0,
                                         /*colormap=*/nullptr) != 0,
                   source_name, "corrupt PNG data: " << png.message);
  return image;
}

void WritePng(const std::string& path, const Image& image) {
  WriteFileAtomic(path, EncodePng(image));
}

Image ReadPng(const std::string& path) {
  // A 16k x 16k RGB PNG compresses to far less than this; the bound only stops runaway reads.
  constexpr uint64_t kMaxPngBytes = 1ull << 30;
  return DecodePng(ReadFileToString(path, kMaxPngBytes), path);
}

}  // namespace caoa
