// A tiny simulated world and its S2C-Completion dataset, the fixture of the tests that train or
// align on one (pipeline, training jobs): two scenes of six annotated objects, 24 frames each.
#pragma once

#include <string>

#include "caoa/dataset/s2c_builder.h"

namespace caoa {

struct TinyWorldOptions {
  std::string world_dir;    // Receives the world (scans/, shapenet/, scan2cad/, s2c_completion/).
  std::string dataset_dir;  // Receives the S2C-Completion dataset named "tiny".
  int target_points = 1024;
  double test_fraction = S2cBuildOptions().test_fraction;
};

void BuildTinyWorldAndDataset(const TinyWorldOptions& options);

}  // namespace caoa
