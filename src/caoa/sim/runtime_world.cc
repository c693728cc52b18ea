#include "caoa/sim/runtime_world.h"

#include "caoa/sim/world.h"
#include "caoa/util/file.h"

namespace caoa {

std::vector<int> DefaultRuntimeObjectCounts() { return {7, 16, 20}; }

std::string EnsureRuntimeWorld(const std::string& work_dir, int object_count) {
  const std::string world_dir =
      JoinPaths(work_dir, "runtime_world_" + std::to_string(object_count));
  if (FileExists(JoinPaths(world_dir, "scan2cad/full_annotations.json"))) return world_dir;
  WorldOptions world = NamedWorld("val", world_dir);
  world.name = "runtime";
  world.num_scenes = 1;
  world.first_scene_index = 9700 + object_count;
  world.seed = 4040 + object_count;
  world.room.fixed_object_count = object_count;
  world.missing_instance_probability = 0.0;
  GenerateWorld(world);
  FinalizeWorld(world_dir);
  return world_dir;
}

}  // namespace caoa
