// `caoa simulate`: option parsing and printing only; the work is in caoa/sim/simulate_job.h.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>

#include "caoa/exe/commands.h"
#include "caoa/sim/simulate_job.h"
#include "caoa/sim/twin_world.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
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
    std::printf(
        "shard %s done; run the remaining shards, then any shard again (or --resume) to "
        "finalise the annotations\n",
        options.world.shard.ToString().c_str());
    return;
  }
  std::printf("\nwrote %d scans to %s\n\n%s", report.scans, options.world.out_dir.c_str(),
              report.statistics.c_str());
}

// "id,id,..." or "@file" (one id a line).
std::vector<std::string> ParseScanList(const std::string& text) {
  std::string list = text;
  if (!text.empty() && text[0] == '@') {
    list = ReadFileToString(text.substr(1));
    for (char& c : list) {
      if (c == '\n' || c == '\r') c = ',';
    }
  }
  std::vector<std::string> ids;
  std::string id;
  for (const char c : list + ",") {
    if (c == ',') {
      if (!id.empty()) ids.push_back(id);
      id.clear();
    } else if (c != ' ') {
      id += c;
    }
  }
  CAOA_CHECK_INPUT(!text.empty() && !ids.empty(), "--scans", "no scan ids in '" << text << "'");
  return ids;
}

void PrintTwinReport(const TwinWorldOptions& options, const TwinWorldReport& report) {
  if (options.dry_run) {
    std::printf("dry run: %zu layouts (no scanning)\n", report.scans.size());
  }
  double seconds = 0, cpu = 0;
  int timed = 0;
  for (const TwinScanSummary& s : report.scans) {
    if (s.kept) continue;
    if (!s.skip_reason.empty()) {
      std::printf("%s  skipped: %s\n", s.scan_id.c_str(), s.skip_reason.c_str());
      continue;
    }
    seconds += s.seconds;
    cpu += s.cpu_seconds;
    ++timed;
    if (options.dry_run) {
      std::printf("%s  %2d models + %2d clutter, room %.1f x %.1f m\n", s.scan_id.c_str(), s.models,
                  s.clutter, s.room_width_m, s.room_depth_m);
      continue;
    }
    std::printf(
        "%s  %2d models + %2d clutter, room %.1f x %.1f m, %6d vertices, %5d segments, "
        "%.2f s (%.2f s CPU)\n",
        s.scan_id.c_str(), s.models, s.clutter, s.room_width_m, s.room_depth_m, s.vertices,
        s.segments, s.seconds, s.cpu_seconds);
  }
  if (timed > 0) {
    std::printf("%s %d scans in %.1f s (%.2f s per scan; CPU %.2f s per scan)\n",
                options.dry_run ? "laid out" : "built", timed, seconds, seconds / timed,
                cpu / timed);
  }
  for (const auto& [reason, count] : report.skip_counts) {
    std::printf("skipped (%s): %d\n", reason.c_str(), count);
  }
  if (!options.dry_run) {
    if (report.finalized) {
      std::printf("finalised %s: %d scans in the merged annotations\n", options.out_dir.c_str(),
                  report.finalized_scans);
    } else {
      std::printf(
          "shard %s done; run the remaining shards, then any shard again with --resume to "
          "finalise the annotations\n",
          options.shard.ToString().c_str());
    }
  }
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
                 "named world: train, val, tiny, or twin (the real S2C layouts: --library, --s2c; "
                 "docs/twin-world.md)");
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
  app.add_option("--pictures", options.pictures,
                 "PNGs of the first N scenes (twin: of the first N scans built)");
  TwinWorldOptions twin;
  std::string twin_scans;
  app.add_option("--library", twin.library_dir,
                 "twin: the CAD library of the real layouts (e.g. the real pool, with its index)");
  app.add_option("--s2c", twin.s2c_dir, "twin: folder of the real S2C-Completion per-scene files");
  app.add_option(
      "--scannet-meta", twin.scannet_meta_dir,
      "twin: folder of scannetv2_train.txt / _val.txt (default <s2c>/../../scannet/meta)");
  app.add_option("--split", twin.split, "twin: train, val or all (default val)");
  app.add_option("--scans", twin_scans, "twin: these scans only, id,id,... or @file");
  std::string real_scans;
  app.add_option("--real-scans", real_scans,
                 "twin: folder of real ScanNet scan folders; pictures show the real scan above");
  std::vector<double> deviation;
  app.add_option("--deviation", deviation,
                 "twin: scanned objects deviate from their annotation: translation sigma (m), "
                 "yaw sigma (deg), log-scale sigma; default 0 0 0 (off)")
      ->expected(3);
  app.add_option(
      "--similar-models", twin.deviation.similar_model_share,
      "twin: share of the objects scanned as a similar library model of the same "
      "synset stretched into the annotated box (the annotation stays; default 0.2, 0 = off)");
  app.add_option("--similar-model-candidates", twin.deviation.similar_model_candidates,
                 "twin: the similar model is drawn from this many with the closest box "
                 "proportions");
  app.add_option("--object-segment-share", twin.object_segment_share,
                 "twin: a segment goes to the object holding at least this share of its vertices "
                 "(else to its majority instance; 1 = majority only)");
  app.add_option("--surface-sigma", twin.deviation.surface_sigma_m,
                 "twin: scanned surfaces bent by a smooth random field of this standard "
                 "deviation per axis (m; default 0.03, 0 = off)");
  app.add_option("--surface-wavelength", twin.deviation.surface_wavelength_m,
                 "twin: the bending field's wavelength (m)");
  app.add_flag("--dry-run", twin.dry_run,
               "twin: lay out the rooms only (no scanning); writes twin_dry_run.json to --out");
  if (const int code = ParseCommandOptions(&app, argc, argv); code >= 0) return code;
  if (choice.world == "twin") {
    twin.out_dir = choice.out_dir;
    twin.shard = ParseShard(shard);
    twin.resume = choice.resume;
    if (choice.seed >= 0) twin.seed = static_cast<uint64_t>(choice.seed);
    if (!twin_scans.empty()) twin.scans = ParseScanList(twin_scans);
    if (deviation.size() == 3) {
      twin.deviation.translation_sigma_m = deviation[0];
      twin.deviation.yaw_sigma_deg = deviation[1];
      twin.deviation.scale_sigma = deviation[2];
    }
    TwinJobOptions job;
    job.world = twin;
    job.pictures = options.pictures;
    job.real_scans = real_scans;
    const TwinJobReport report = RunTwinJob(job);
    PrintTwinReport(twin, report.world);
    for (const std::string& path : report.pictures) std::printf("wrote %s\n", path.c_str());
    return 0;
  }
  choice.shard = ParseShard(shard);
  options.world = WorldOptionsOf(choice);
  const SimulateJobReport report = RunSimulateJob(options);
  PrintReport(options, report);
  return 0;
}

}  // namespace caoa
