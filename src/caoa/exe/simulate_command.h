// `caoa simulate`: generate a simulated world (CAD library, rooms, scans, annotations).
#pragma once

#include <string>

#include "caoa/sim/world.h"

namespace caoa {

struct SimulateCommandOptions {
  WorldOptions world;
  std::string compare_real;  // Folder of real S2C-Completion per-scene files to compare with.
  int pictures = 2;          // PNGs of the first N scenes of this shard (and of the library).
};

// Generates the shard's scenes; when the run covers every shard's scenes (no --shard, or the
// last shard found all scenes present), finalises the annotations and prints the statistics.
int RunSimulateJob(const SimulateCommandOptions& options);

}  // namespace caoa
