// PNG pictures of simulated worlds: each scan next to its ground-truth CAD layout, and a few CAD
// models per category.
#pragma once

#include <string>
#include <vector>

#include "caoa/render/image.h"
#include "caoa/sim/world.h"

namespace caoa {

// Renders `scene_id` of a world folder (scan with its colours | posed GT CAD models coloured by
// instance), bird's-eye, as one image.
Image RenderScanAndLayout(const std::string& world_dir, const std::string& scene_id);
// Up to `per_category` models of each category of the library under `library_root`.
Image RenderCadLibraryOverview(const std::string& library_root, int per_category);

// Writes <out>/pictures/<scene>_scan_vs_cad.png for the first `count` summaries and
// <out>/pictures/cad_library.png (shard 0 only); returns the paths written.
std::vector<std::string> WriteWorldPictures(const WorldOptions& world,
                                            const std::vector<SceneSummary>& summaries, int count);

// A twin scan (`caoa simulate --world twin`, twin_world.h) in a row of views from one bird's-eye
// viewpoint, in the twin's axis-aligned frame: colours, ground-truth instances (the aggregation,
// one colour per group, wall and floor grey) and segments. With `real_scene_dir` (the real scan of
// the same id, which shares the raw frame), the real scan's three views in a first row.
Image RenderTwinScan(const std::string& twin_scene_dir, const std::string& real_scene_dir = "");

}  // namespace caoa
