// Montages: several images side by side or in a grid, with captions and an optional title.
#pragma once

#include <string>
#include <vector>

#include "caoa/render/color.h"
#include "caoa/render/image.h"

namespace caoa {

struct MontageOptions {
  int columns = 0;   // Images per row; 0 puts all of them in one row.
  int padding = 10;  // Pixels around and between cells.
  int caption_scale = 2;
  std::string title;  // Centred above the grid when not empty.
  int title_scale = 3;
  Rgb background = colors::kWhite;
  Rgb text_color = colors::kBlack;
};

// Lays the images out row by row in equal cells (the largest image's size); each image is centred
// in its cell with its caption (captions[i], which may be missing or empty) centred above it and
// shortened with ".." when wider than the cell. With R rows and C columns the result is
//   width  = C * cell_width + (C + 1) * padding,
//   height = title_height + R * (caption_height + cell_height) + (R + 1) * padding,
// where caption_height = LineHeight(caption_scale) + padding / 2 when any caption is non-empty
// (else 0) and title_height = LineHeight(title_scale) + padding when there is a title (else 0).
// Throws caoa::Error when `images` is empty or there are more captions than images.
Image Compose(const std::vector<Image>& images, const std::vector<std::string>& captions = {},
              const MontageOptions& options = {});

}  // namespace caoa
