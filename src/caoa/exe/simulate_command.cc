#include "caoa/exe/simulate_command.h"

#include <CLI/CLI.hpp>
#include <cstdio>

#include "caoa/eval/annotation_statistics.h"
#include "caoa/exe/commands.h"
#include "caoa/exe/pictures.h"
#include "caoa/io/json.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/logging.h"

namespace caoa {

namespace {

bool AllScenesPresent(const WorldOptions& world) {
  for (int k = 0; k < world.num_scenes; ++k) {
    char name[64];
    std::snprintf(name, sizeof(name), "s2c_completion/per_scene/s2c_v2_completion_scene%04d_00.json",
                  world.first_scene_index + k);
    if (!FileExists(JoinPaths(world.out_dir, name))) return false;
  }
  return true;
}

void WriteWorldManifest(const SimulateCommandOptions& options, const std::string& statistics) {
  const WorldOptions& w = options.world;
  Json json = {{"name", w.name},
               {"seed", w.seed},
               {"num_scenes", w.num_scenes},
               {"first_scene_index", w.first_scene_index},
               {"cad_split", w.cad_split},
               {"library_seed", w.library.seed},
               {"models_per_large_category", w.library.models_per_large_category},
               {"models_per_small_category", w.library.models_per_small_category},
               {"scan_frames", w.scan.num_frames},
               {"tsdf_voxel_m", w.scan.tsdf_voxel_m},
               {"missing_instance_probability", w.missing_instance_probability},
               {"statistics_markdown", statistics}};
  WriteJsonFile(JoinPaths(w.out_dir, "world.json"), json, 1);
}

}  // namespace

int RunSimulateJob(const SimulateCommandOptions& options) {
  // The real annotation is read before the simulation, so that a wrong --compare-real stops the
  // command at once rather than after the world is generated.
  AnnotationStatistics real_stats;
  const bool have_real = !options.compare_real.empty();
  if (have_real) {
    CAOA_CHECK_INPUT(DirectoryExists(options.compare_real), options.compare_real,
                     "--compare-real: folder not found");
    real_stats = ComputeAnnotationStatistics(ReadS2cFolder(options.compare_real));
    CAOA_CHECK_INPUT(real_stats.num_scans > 0, options.compare_real,
                     "--compare-real: no per-scene JSON file in the folder");
  }
  const std::vector<SceneSummary> summaries = GenerateWorld(options.world);
  double seconds = 0;
  for (const SceneSummary& s : summaries) {
    seconds += s.seconds;
    std::printf("%s  %-22s %2d annotated / %2d placed objects, %6d vertices, %.1f s\n",
                s.scene_id.c_str(), s.room_type.c_str(), s.annotated_objects, s.placed_objects,
                s.vertices, s.seconds);
  }
  if (!summaries.empty()) {
    std::printf("simulated %zu scenes in %.1f s (%.2f s per scene)\n", summaries.size(), seconds,
                seconds / summaries.size());
  }
  if (options.pictures > 0) {
    WriteWorldPictures(options.world, summaries, options.pictures);
  }
  if (!AllScenesPresent(options.world)) {
    std::printf("shard %s done; run the remaining shards, then any shard again (or --resume) to "
                "finalise the annotations\n", options.world.shard.ToString().c_str());
    return 0;
  }
  const int scans = FinalizeWorld(options.world.out_dir);
  const std::vector<ScanAnnotation> simulated =
      ReadS2cFolder(JoinPaths(options.world.out_dir, "s2c_completion/per_scene"));
  const AnnotationStatistics sim_stats = ComputeAnnotationStatistics(simulated);
  const std::string table = FormatStatisticsComparison(sim_stats, have_real ? &real_stats : nullptr);
  std::printf("\nwrote %d scans to %s\n\n%s", scans, options.world.out_dir.c_str(), table.c_str());
  WriteWorldManifest(options, table);
  return 0;
}

int RunSimulate(int argc, char** argv) {
  SimulateCommandOptions options;
  std::string world_name, shard = "0/1", out;
  int scenes = 0, first_index = -1, frames = 0, objects = -1;
  long long seed = -1;
  std::string cad_split;
  bool resume = false;
  CLI::App app("Generate a simulated world in the ScanNet / Scan2CAD / ShapeNet layouts",
               "caoa simulate");
  app.add_option("--out", out, "output folder")->required();
  app.add_option("--world", world_name, "named world: train, val or tiny (sets the defaults below)");
  app.add_option("--scenes", scenes, "number of scenes (0 = the named world's, 1 without --world)");
  app.add_option("--seed", seed, "world seed (-1 = the named world's, 1 without --world)");
  app.add_option("--first-index", first_index,
                 "index of the first scene (scene%04d_00; -1 = the named world's, 0 without --world)");
  app.add_option("--cad-split", cad_split,
                 "CAD models that furnish the rooms: train, test, all (default: the named world's)");
  app.add_option("--objects", objects,
                 "fixed number of annotated objects per room (0 = real distribution, -1 = the "
                 "named world's)");
  app.add_option("--frames", frames, "depth frames per scan (0 = the named world's)");
  app.add_option("--shard", shard, "i/N: generate only scenes k with k mod N == i");
  app.add_flag("--resume", resume, "keep scenes that are already complete");
  app.add_option("--compare-real", options.compare_real,
                 "folder of real S2C-Completion per-scene JSON files to compare statistics with");
  app.add_option("--pictures", options.pictures, "PNGs of the first N scenes");
  if (const int code = ParseCommandOptions(&app, argc, argv); code >= 0) return code;
  options.world = world_name.empty() ? WorldOptions() : NamedWorld(world_name, out);
  options.world.out_dir = out;
  if (scenes > 0) options.world.num_scenes = scenes;
  if (seed >= 0) options.world.seed = static_cast<uint64_t>(seed);
  if (first_index >= 0) options.world.first_scene_index = first_index;
  if (!cad_split.empty()) options.world.cad_split = cad_split;
  if (frames > 0) options.world.scan.num_frames = frames;
  if (objects >= 0) options.world.room.fixed_object_count = objects;
  options.world.shard = ParseShard(shard);
  options.world.resume = resume;
  return RunSimulateJob(options);
}

}  // namespace caoa
