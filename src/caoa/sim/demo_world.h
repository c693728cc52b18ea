// The simulated scene of `caoa demo`: one room of the tiny world with a fixed number of annotated
// objects, generated once into the demo's working folder and reused afterwards.
#pragma once

#include <cstdint>
#include <string>

namespace caoa {

struct DemoWorldOptions {
  std::string work_dir = "out/demo";  // The world goes to <work_dir>/world_seed<seed>_<objects>.
  int num_objects = 10;               // Objects placed in the simulated room.
  uint64_t seed = 7;                  // Seed of the simulated scene.
  void Check() const;                 // Throws InputError naming the option.
};

struct DemoWorld {
  std::string dir;      // World folder (ScanNet / Scan2CAD / ShapeNet layouts).
  bool cached = false;  // Found complete from an earlier run, not generated.
  double seconds = 0.0;
};

// Generates the demo's world unless its Scan2CAD annotation already exists.
DemoWorld SimulateDemoWorld(const DemoWorldOptions& options);

}  // namespace caoa
