// Pictures of completion samples (`caoa dataset view`): object points black, context grey, target
// (the complete CAD surface) green, one image per sample, several in a captioned montage
// (render/raster.h). Here rather than in dataset/, which does not draw.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "caoa/dataset/sample.h"
#include "caoa/render/color.h"
#include "caoa/render/image.h"

namespace caoa {

struct ViewerOptions {
  int width = 420;  // One sample's image, pixels.
  int height = 360;
  int columns = 3;            // Montage columns.
  float azimuth_deg = 35.0f;  // View direction (render/raster.h AutoFrame).
  float elevation_deg = 28.0f;
  float object_radius_px = 1.8f;
  float context_radius_px = 1.0f;
  float target_radius_px = 1.0f;
  bool show_context = true;
  bool show_target = true;
  // Dense clouds are thinned to these many points (seeded), which keeps the object legible.
  int max_context_points = 20000;
  int max_target_points = 6000;
  Rgb object_color = colors::kBlack;
  Rgb context_color = Rgb(175, 175, 175);
  Rgb target_color = colors::kGreen;
  // The frame fits the object and target box grown by this share of its diagonal on each side,
  // so that some context around the object shows.
  float context_margin = 0.2f;
  std::string title;   // Montage title; empty: a colour legend.
  uint64_t seed = 1;   // Thinning.
  void Check() const;  // Throws InputError.
};

// "scene0000_00/3 chair (train)": id, benchmark class and split.
std::string SampleCaption(const CompletionSample& sample);

// One sample. Scan-frame samples (S2C-Completion) are viewed with +Z up, model-frame ones
// (synthetic datasets) with +Y up. Throws caoa::Error when the sample has no points at all.
Image RenderSample(const CompletionSample& sample, const ViewerOptions& options = {});
// Every sample in a grid of options.columns, captioned. Throws caoa::Error when empty.
Image RenderSampleMontage(const std::vector<CompletionSample>& samples,
                          const ViewerOptions& options = {});

struct ViewDatasetOptions {
  std::string dataset_dir;
  std::string name = "s2c";
  std::string out_png;
  std::string split;                    // "" = any split.
  int count = 6;                        // Samples shown, spread evenly over the dataset...
  std::vector<std::string> sample_ids;  // ... unless these are given.
  ViewerOptions viewer;
  void Check() const;  // Throws InputError.
};

// Renders samples of a stored dataset (storage.h) into one PNG (written atomically). Returns the
// number of samples shown. Throws InputError on unknown sample ids or an empty selection.
int ViewDataset(const ViewDatasetOptions& options);

}  // namespace caoa
