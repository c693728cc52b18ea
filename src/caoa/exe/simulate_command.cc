// `caoa simulate`: option parsing and printing only; the work is in caoa/sim/simulate_job.h.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>

#include "caoa/exe/commands.h"
#include "caoa/sim/simulate_job.h"
#include "caoa/util/shard.h"

namespace caoa {

namespace {

void PrintReport(const SimulateJobOptions& options, const SimulateJobReport& report) {
  double seconds = 0;
  for (const SceneSummary& s : report.scenes) {
    seconds += s.seconds;
    std::printf("%s  %-22s %2d annotated / %2d placed objects, %6d vertices, %.1f s\n",
                s.scene_id.c_str(), s.room_type.c_str(), s.annotated_objects, s.placed_objects,
                s.vertices, s.seconds);
  }
  if (!report.scenes.empty()) {
    std::printf("simulated %zu scenes in %.1f s (%.2f s per scene)\n", report.scenes.size(),
                seconds, seconds / report.scenes.size());
  }
  for (const std::string& path : report.pictures) std::printf("wrote %s\n", path.c_str());
  if (!report.finalized) {
    std::printf("shard %s done; run the remaining shards, then any shard again (or --resume) to "
                "finalise the annotations\n", options.world.shard.ToString().c_str());
    return;
  }
  std::printf("\nwrote %d scans to %s\n\n%s", report.scans, options.world.out_dir.c_str(),
              report.statistics.c_str());
}

}  // namespace

int RunSimulate(int argc, char** argv) {
  SimulateJobOptions options;
  WorldChoice choice;
  std::string shard = "0/1";
  CLI::App app("Generate a simulated world in the ScanNet / Scan2CAD / ShapeNet layouts",
               "caoa simulate");
  app.add_option("--out", choice.out_dir, "output folder")->required();
  app.add_option("--world", choice.world,
                 "named world: train, val or tiny (sets the defaults below)");
  app.add_option("--scenes", choice.scenes,
                 "number of scenes (0 = the named world's, 1 without --world)");
  app.add_option("--seed", choice.seed, "world seed (-1 = the named world's, 1 without --world)");
  app.add_option(
      "--first-index", choice.first_index,
      "index of the first scene (scene%04d_00; -1 = the named world's, 0 without --world)");
  app.add_option(
      "--cad-split", choice.cad_split,
      "CAD models that furnish the rooms: train, test, all (default: the named world's)");
  app.add_option("--objects", choice.objects,
                 "fixed number of annotated objects per room (0 = real distribution, -1 = the "
                 "named world's)");
  app.add_option("--frames", choice.frames, "depth frames per scan (0 = the named world's)");
  app.add_option("--shard", shard, "i/N: generate only scenes k with k mod N == i");
  app.add_flag("--resume", choice.resume, "keep scenes that are already complete");
  app.add_option("--compare-real", options.compare_real,
                 "folder of real S2C-Completion per-scene JSON files to compare statistics with");
  app.add_option("--pictures", options.pictures, "PNGs of the first N scenes");
  if (const int code = ParseCommandOptions(&app, argc, argv); code >= 0) return code;
  choice.shard = ParseShard(shard);
  options.world = WorldOptionsOf(choice);
  const SimulateJobReport report = RunSimulateJob(options);
  PrintReport(options, report);
  return 0;
}

}  // namespace caoa
