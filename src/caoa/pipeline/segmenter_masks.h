// The built-in segmenter (segment/segment.h) as the mask source of an align job
// (AlignJobOptions::segment and ::mask_settings).
#pragma once

#include <functional>
#include <string>

#include "caoa/io/scannet.h"
#include "caoa/pipeline/scan_objects.h"

namespace caoa {

// The SHA-256 of the segmenter model and the runner-up ratio: what decides its masks
// (AlignJobOptions::mask_settings).
std::string SegmenterSettings(const std::string& path, double runner_up_ratio);

// Masks from the built-in segmenter for AlignJobOptions::segment. Each object carries the
// classifier's CategoryRanking with `runner_up_ratio` (scan_objects.h): its class and runners-up,
// redrawn by the aligner among the scan's candidate models' categories when they are known;
// instances it takes for no CAD object are fallbacks (ScanObject::fallback) for the scan's
// unclaimed model slots. Throws InputError for a bad model file or ratio.
std::function<ScanObjects(const ScanNetScene&)> LoadSegmenterMasks(
    const std::string& path, double runner_up_ratio = kDefaultRunnerUpRatio);

}  // namespace caoa
