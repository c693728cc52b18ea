#include "caoa/render/montage.h"

#include <algorithm>

#include "caoa/render/font.h"
#include "caoa/util/check.h"

namespace caoa {

Image Compose(const std::vector<Image>& images, const std::vector<std::string>& captions,
              const MontageOptions& options) {
  CAOA_CHECK(!images.empty()) << "nothing to compose";
  CAOA_CHECK_LE(captions.size(), images.size());
  CAOA_CHECK_GE(options.padding, 0);
  const int count = static_cast<int>(images.size());
  const int columns = options.columns > 0 ? std::min(options.columns, count) : count;
  const int rows = (count + columns - 1) / columns;

  int cell_width = 0, cell_height = 0;
  for (const Image& image : images) {
    cell_width = std::max(cell_width, image.width());
    cell_height = std::max(cell_height, image.height());
  }
  const bool has_captions =
      std::any_of(captions.begin(), captions.end(),
                  [](const std::string& caption) { return !caption.empty(); });
  const int padding = options.padding;
  const int caption_height = has_captions ? LineHeight(options.caption_scale) + padding / 2 : 0;
  const int title_height = options.title.empty() ? 0 : LineHeight(options.title_scale) + padding;

  const int width = columns * cell_width + (columns + 1) * padding;
  const int height = title_height + rows * (caption_height + cell_height) + (rows + 1) * padding;
  Image montage(width, height, options.background);
  if (!options.title.empty()) {
    const std::string title = FitText(options.title, width - 2 * padding, options.title_scale);
    DrawTextAnchored(&montage, title, width / 2, padding, options.text_color, options.title_scale,
                     TextAlign::kCenter);
  }
  for (int i = 0; i < count; ++i) {
    const int cell_x = padding + (i % columns) * (cell_width + padding);
    const int cell_y =
        title_height + padding + (i / columns) * (caption_height + cell_height + padding);
    if (i < static_cast<int>(captions.size()) && !captions[i].empty()) {
      const std::string caption = FitText(captions[i], cell_width, options.caption_scale);
      DrawTextAnchored(&montage, caption, cell_x + cell_width / 2, cell_y, options.text_color,
                       options.caption_scale, TextAlign::kCenter);
    }
    const Image& image = images[i];
    montage.Paste(image, cell_x + (cell_width - image.width()) / 2,
                  cell_y + caption_height + (cell_height - image.height()) / 2);
  }
  return montage;
}

}  // namespace caoa
