// The simulated scenes of `caoa benchmark`'s runtime table (the CAOA paper's Table 3): one scene
// with a fixed number of annotated objects per row, generated once into the benchmark's working
// folder and kept for later runs.
#pragma once

#include <string>
#include <vector>

namespace caoa {

// The paper's Table 3 rows: scenes with 7, 16 and 20 objects.
std::vector<int> DefaultRuntimeObjectCounts();

// The world folder <work_dir>/runtime_world_<object_count>, holding one "val"-style scene with
// exactly `object_count` annotated objects (seeds derived from the count), generated when it
// holds no complete world yet (its scan2cad/full_annotations.json is missing).
std::string EnsureRuntimeWorld(const std::string& work_dir, int object_count);

}  // namespace caoa
