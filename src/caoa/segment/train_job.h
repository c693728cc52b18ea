// The job behind `caoa train segmenter`: train the built-in segmenter on one world, save it,
// evaluate it on another world, and record both in a manifest beside the model.
#pragma once

#include <string>

#include "caoa/segment/segment.h"

namespace caoa {

struct SegmenterTrainJobOptions {
  SegmenterTrainOptions train;
  SegmenterEvalOptions eval;
  std::string out_dir;  // Gets segmenter.json and manifest.json.
  std::string command;  // The command line recorded in the manifest.
};

struct SegmenterTrainJobResult {
  SegmenterTrainReport report;
  SegmentationMetrics metrics;  // On options.eval's world.
  std::string model_path;
  std::string sha256;  // Of the model file.
};

// Writes <out>/segmenter.json and <out>/manifest.json: the model's size and SHA-256, the command,
// the options, both worlds' world.json parameters (null for a world without one), the training
// report and the evaluation metrics. Both world.json files are read before the training, so that a
// malformed one stops the job at once. Throws InputError.
SegmenterTrainJobResult RunSegmenterTrainJob(const SegmenterTrainJobOptions& options);

}  // namespace caoa
