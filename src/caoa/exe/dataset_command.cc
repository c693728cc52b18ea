// `caoa dataset s2c` and `caoa dataset view`: option parsing only; the work is in
// caoa/dataset/s2c_builder.h and caoa/pipeline/dataset_pictures.h.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>
#include <vector>

#include "caoa/dataset/s2c_builder.h"
#include "caoa/exe/commands.h"
#include "caoa/pipeline/dataset_pictures.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/shard.h"

namespace caoa {

int RunDatasetS2c(int argc, char** argv) {
  S2cBuildOptions options;
  std::string world, shard = "0/1";
  bool associate = false;
  CLI::App app(
      "Build the S2C-Completion dataset: object, context and target points of every "
      "(CAD annotation, scan instance) pair",
      "caoa dataset s2c");
  app.add_option("--world", world,
                 "a world folder in the ScanNet / S2C-Completion / ShapeNet layout (sets --scans "
                 "<world>/scans, --annotations <world>/s2c_completion/per_scene, --cad "
                 "<world>/shapenet)");
  app.add_option("--scans", options.scans_dir, "folder of ScanNet scene folders");
  app.add_option("--annotations", options.annotations,
                 "folder of S2C-Completion per-scene JSON files, or a full_annotations.json");
  app.add_option("--cad", options.cad_root, "CAD library in the ShapeNet layout");
  app.add_option("--out", options.out_dir, "dataset folder")->required();
  app.add_option("--name", options.name, "dataset name (file names <name>.<i>-of-<N>.*)");
  app.add_option("--context-radius", options.context_radius_m, "R_ctxt in metres");
  app.add_option("--target-points", options.target_points,
                 "points sampled on the posed CAD surface");
  app.add_option("--seed", options.seed, "split and sampling seed");
  app.add_option("--test-fraction", options.test_fraction,
                 "share of test pairs (the paper's 1864 / 8535)");
  app.add_option("--shard", shard, "i/N: build only scans k with k mod N == i");
  app.add_flag("--resume", options.resume, "keep a complete shard built with the same options");
  app.add_flag("--associate", associate,
               "associate CAD models with instances geometrically instead of trusting the "
               "annotation's scannet_instance_id");
  app.add_flag("--box-only", options.association.box_only,
               "with --associate: score against the posed CAD box, not its surface");
  app.add_option("--scenes", options.only_scenes, "only these scans")->delimiter(',');
  if (const int code = ParseCommandOptions(&app, argc, argv); code >= 0) return code;
  if (!world.empty()) {
    if (options.scans_dir.empty()) options.scans_dir = JoinPaths(world, "scans");
    if (options.annotations.empty()) {
      options.annotations = JoinPaths(world, "s2c_completion/per_scene");
    }
    if (options.cad_root.empty()) options.cad_root = JoinPaths(world, "shapenet");
  }
  options.shard = ParseShard(shard);
  options.use_truth_ids = !associate;
  const S2cBuildReport report = BuildS2cDataset(options);
  // An empty dataset is reported (the summary's "warning: empty dataset" line and the log's
  // warning), not an error: one shard of a sharded build may hold no pair.
  std::printf("%s", report.Summary().c_str());
  return 0;
}

int RunDatasetView(int argc, char** argv) {
  ViewDatasetOptions options;
  CLI::App app(
      "Render samples of a completion dataset (object black, context grey, target "
      "green) into a PNG montage",
      "caoa dataset view");
  app.add_option("--dataset", options.dataset_dir, "dataset folder")->required();
  app.add_option("--name", options.name, "dataset name (a kind's name works too: sn-indoor for snindoor)");
  app.add_option("--out", options.out_png, "output PNG")->required();
  app.add_option("--split", options.split, "only samples of this split (train / test)");
  app.add_option("--count", options.count, "samples shown, spread over the dataset");
  app.add_option("--samples", options.sample_ids, "these sample ids instead")->delimiter(',');
  app.add_option("--columns", options.viewer.columns, "montage columns");
  app.add_option("--width", options.viewer.width, "pixels per sample");
  app.add_option("--height", options.viewer.height, "pixels per sample");
  app.add_option("--azimuth", options.viewer.azimuth_deg, "view azimuth, degrees");
  app.add_option("--elevation", options.viewer.elevation_deg, "view elevation, degrees");
  bool no_context = false, no_target = false;
  app.add_flag("--no-context", no_context, "hide the context points");
  app.add_flag("--no-target", no_target, "hide the target points");
  if (const int code = ParseCommandOptions(&app, argc, argv); code >= 0) return code;
  options.viewer.show_context = !no_context;
  options.viewer.show_target = !no_target;
  const int shown = ViewDataset(options);
  std::printf("wrote %s (%d samples)\n", options.out_png.c_str(), shown);
  return 0;
}

}  // namespace caoa
