#include "caoa/testing/tiny_world.h"

#include "caoa/sim/world.h"
#include "caoa/util/file.h"

namespace caoa {

void BuildTinyWorldAndDataset(const TinyWorldOptions& options) {
  WorldOptions world = NamedWorld("tiny", options.world_dir);
  world.num_scenes = 2;
  world.scan.num_frames = 24;
  world.room.fixed_object_count = 6;
  GenerateWorld(world);
  FinalizeWorld(options.world_dir);
  S2cBuildOptions dataset;
  dataset.scans_dir = JoinPaths(options.world_dir, "scans");
  dataset.annotations = JoinPaths(options.world_dir, "s2c_completion/per_scene");
  dataset.cad_root = JoinPaths(options.world_dir, "shapenet");
  dataset.out_dir = options.dataset_dir;
  dataset.name = "tiny";
  dataset.target_points = options.target_points;
  dataset.test_fraction = options.test_fraction;
  BuildS2cDataset(dataset);
}

}  // namespace caoa
