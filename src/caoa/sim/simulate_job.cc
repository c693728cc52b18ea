#include "caoa/sim/simulate_job.h"

#include <cstdio>

#include "caoa/eval/annotation_statistics.h"
#include "caoa/io/json.h"
#include "caoa/sim/world_pictures.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/manifest.h"

namespace caoa {

namespace {

bool AllScenesPresent(const WorldOptions& world) {
  for (int k = 0; k < world.num_scenes; ++k) {
    char name[64];
    std::snprintf(name, sizeof(name),
                  "s2c_completion/per_scene/s2c_v2_completion_scene%04d_00.json",
                  world.first_scene_index + k);
    if (!FileExists(JoinPaths(world.out_dir, name))) return false;
  }
  return true;
}

void WriteWorldManifest(const SimulateJobOptions& options, const std::string& statistics) {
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
  WriteManifest(JoinPaths(w.out_dir, "world.json"), json);
}

}  // namespace

WorldOptions WorldOptionsOf(const WorldChoice& choice) {
  WorldOptions world =
      choice.world.empty() ? WorldOptions() : NamedWorld(choice.world, choice.out_dir);
  world.out_dir = choice.out_dir;
  if (choice.scenes > 0) world.num_scenes = choice.scenes;
  if (choice.seed >= 0) world.seed = static_cast<uint64_t>(choice.seed);
  if (choice.first_index >= 0) world.first_scene_index = choice.first_index;
  if (!choice.cad_split.empty()) world.cad_split = choice.cad_split;
  if (choice.frames > 0) world.scan.num_frames = choice.frames;
  if (choice.objects >= 0) world.room.fixed_object_count = choice.objects;
  world.shard = choice.shard;
  world.resume = choice.resume;
  return world;
}

SimulateJobReport RunSimulateJob(const SimulateJobOptions& options) {
  AnnotationStatistics real_stats;
  const bool have_real = !options.compare_real.empty();
  if (have_real) {
    CAOA_CHECK_INPUT(DirectoryExists(options.compare_real), options.compare_real,
                     "--compare-real: folder not found");
    real_stats = ComputeAnnotationStatistics(ReadS2cFolder(options.compare_real));
    CAOA_CHECK_INPUT(real_stats.num_scans > 0, options.compare_real,
                     "--compare-real: no per-scene JSON file in the folder");
  }
  SimulateJobReport report;
  report.scenes = GenerateWorld(options.world);
  if (options.pictures > 0) {
    report.pictures = WriteWorldPictures(options.world, report.scenes, options.pictures);
  }
  if (!AllScenesPresent(options.world)) return report;
  report.finalized = true;
  report.scans = FinalizeWorld(options.world.out_dir);
  const std::vector<ScanAnnotation> simulated =
      ReadS2cFolder(JoinPaths(options.world.out_dir, "s2c_completion/per_scene"));
  report.statistics = FormatStatisticsComparison(ComputeAnnotationStatistics(simulated),
                                                 have_real ? &real_stats : nullptr);
  WriteWorldManifest(options, report.statistics);
  return report;
}

TwinJobReport RunTwinJob(const TwinJobOptions& options) {
  CAOA_CHECK_INPUT(options.pictures >= 0, "--pictures", "must be >= 0");
  CAOA_CHECK_INPUT(options.real_scans.empty() || DirectoryExists(options.real_scans),
                   options.real_scans, "--real-scans: folder not found");
  TwinJobReport report;
  report.world = GenerateTwinWorld(options.world);
  if (options.world.dry_run || options.pictures == 0) return report;
  const std::string dir = JoinPaths(options.world.out_dir, "pictures");
  for (const TwinScanSummary& scan : report.world.scans) {
    if (static_cast<int>(report.pictures.size()) >= options.pictures) break;
    if (!scan.skip_reason.empty()) continue;
    const std::string real =
        options.real_scans.empty() ? std::string() : JoinPaths(options.real_scans, scan.scan_id);
    CreateDirectories(dir);
    const std::string path = JoinPaths(dir, scan.scan_id + "_twin.png");
    WritePng(path, RenderTwinScan(JoinPaths(options.world.out_dir, "scans/" + scan.scan_id),
                                  DirectoryExists(real) ? real : ""));
    report.pictures.push_back(path);
  }
  return report;
}

}  // namespace caoa
