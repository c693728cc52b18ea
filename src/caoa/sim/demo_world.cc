#include "caoa/sim/demo_world.h"

#include "caoa/sim/world.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/timer.h"

namespace caoa {

void DemoWorldOptions::Check() const {
  CAOA_CHECK_INPUT(!work_dir.empty(), "--work", "required");
  CAOA_CHECK_INPUT(num_objects >= 1 && num_objects <= 40, "--objects", "must be in [1, 40]");
}

DemoWorld SimulateDemoWorld(const DemoWorldOptions& options) {
  options.Check();
  DemoWorld result;
  result.dir =
      JoinPaths(options.work_dir, StrCat("world_seed", options.seed, "_", options.num_objects));
  // The small library of the tiny world and one room with num_objects annotated objects.
  WorldOptions world = NamedWorld("tiny", result.dir);
  world.name = "demo";
  world.num_scenes = 1;
  world.first_scene_index = 9500;
  world.seed = options.seed;
  world.room.fixed_object_count = options.num_objects;
  const Timer timer;
  // FinalizeWorld writes full_annotations.json: an earlier run that got this far is reused.
  result.cached = FileExists(JoinPaths(result.dir, "scan2cad/full_annotations.json"));
  if (!result.cached) {
    GenerateWorld(world);
    FinalizeWorld(result.dir);
  }
  result.seconds = timer.ElapsedSeconds();
  return result;
}

}  // namespace caoa
