#include "caoa/exe/library_command.h"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "caoa/exe/commands.h"
#include "caoa/io/cad_labels.h"
#include "caoa/pipeline/cad_pool_index.h"
#include "caoa/pipeline/shipped_models.h"
#include "caoa/pipeline/vox_pool.h"
#include "caoa/util/shard.h"

namespace caoa {

void AddCadLabelOptions(CLI::App* app, CadLabelOptions* options) {
  app->add_option("--annotations", options->annotations,
                  "Scan2CAD labels of the library's models: a folder of S2C-Completion per-scene "
                  "files, one such file, or a full_annotations.json (majority symmetry label per "
                  "model; models no annotation names are unlabelled and never SEM examples)");
  app->add_option("--scannet-meta", options->scannet_meta,
                  "folder with ScanNet's scannetv2_{train,val,test}.txt: a model is train when "
                  "it appears in a train scene, else val when in a val scene, else test");
}

int RunLibraryLabel(int argc, char** argv) {
  LabelLibraryOptions options;
  CLI::App app(
      "Write Scan2CAD symmetry labels and ScanNet splits into a CAD library's caoa index "
      "(caoa_library.json, rewritten atomically; a ShapeNet tree without index gets one)",
      "caoa library label");
  app.add_option("--library", options.library, "CAD library root (ShapeNet layout)")->required();
  AddCadLabelOptions(&app, &options.labels);
  app.get_option("--annotations")->required();
  if (const int code = ParseCommandOptions(&app, argc, argv); code >= 0) return code;
  const LabelLibraryResult result = LabelCadLibrary(options);
  std::printf("%s", result.report.Summary().c_str());
  if (!result.skipped.empty()) {
    std::printf("%zu models left out of the new index (unreadable or without area), e.g. %s\n",
                result.skipped.size(), result.skipped.front().c_str());
  }
  std::printf("%s %s\n", result.index_created ? "wrote" : "rewrote", result.index_path.c_str());
  return 0;
}

int RunLibraryImportVox(int argc, char** argv) {
  VoxImportOptions options;
  std::string shard = "0/1";
  bool no_resume = false;
  CLI::App app(
      "Mesh Scan2CAD's .vox distance fields (the real CAD pool) into a CAD library in the "
      "ShapeNet layout with a caoa index",
      "caoa library import-vox");
  app.add_option("--vox", options.vox_root,
                 "folder of <synset>/<id>.vox (with or without dim32/; scripts/unpack_cad_pool.sh "
                 "unpacks the pool into out/real/vox)")
      ->required();
  app.add_option("--index", options.index_csv,
                 "Scan2CAD's scannet_cads.csv: import these models (default: every .vox)");
  app.add_option("--annotations", options.annotations,
                 "S2C per-scene folder or file, or a Scan2CAD full_annotations.json: each model's "
                 "box, which fixes its frame")
      ->required();
  app.add_option("--scannet-meta", options.scannet_meta,
                 "folder with ScanNet's scannetv2_{train,val,test}.txt: a model is train when it "
                 "appears in a train scene, else val when in a val scene, else test");
  app.add_option("--out", options.out, "library folder to write")->required();
  app.add_option("--level", options.mesh.level_voxels, "isosurface level of |d|, voxels");
  bool no_projection = false;
  app.add_flag("--no-projection", no_projection,
               "keep the isosurface shell (level voxels off the surface) instead of moving it "
               "back onto the surface");
  app.add_option("--shard", shard, "i/N: mesh model k of the pool when k mod N == i");
  app.add_flag("--no-resume", no_resume, "mesh every model again (default: keep done ones)");
  app.add_flag("--quiet", options.quiet, "no progress output");
  if (const int code = ParseCommandOptions(&app, argc, argv); code >= 0) return code;
  options.mesh.project_to_surface = !no_projection;
  options.resume = !no_resume;
  options.shard = ParseShard(shard);
  const VoxImportReport report = ImportVoxPool(options);
  std::printf("%s\n", report.Summary().c_str());
  for (const std::string& failure : report.failed) std::printf("  failed: %s\n", failure.c_str());
  return report.failed.empty() ? 0 : 1;
}

int RunLibraryMeshError(int argc, char** argv) {
  VoxMeshErrorOptions options;
  CLI::App app(
      "Mesh error of the pool's isosurface meshes against real ShapeNet meshes of the same "
      "models (Chamfer-L1 and box error in the model frame)",
      "caoa library mesh-error");
  app.add_option("--vox", options.vox_root, "folder of <synset>/<id>.vox")->required();
  app.add_option("--index", options.index_csv, "Scan2CAD's scannet_cads.csv");
  app.add_option("--annotations", options.annotations,
                 "S2C per-scene folder / file or full_annotations.json: the boxes the import uses "
                 "(default: each real mesh's own box)");
  app.add_option("--meshes", options.mesh_roots,
                 "folders of real meshes in the ShapeNet layout (repeatable)")
      ->required();
  app.add_option("--out", options.out, "folder for mesh_error.md / .json")->required();
  app.add_option("--level", options.mesh.level_voxels, "isosurface level of |d|, voxels");
  bool no_projection = false;
  app.add_flag("--no-projection", no_projection, "the raw isosurface shell");
  app.add_option("--samples", options.samples, "surface samples per mesh");
  app.add_option("--seed", options.seed, "sampling seed");
  std::string picture;
  app.add_option("--picture", picture, "also a PNG of every real mesh beside its pool mesh");
  if (const int code = ParseCommandOptions(&app, argc, argv); code >= 0) return code;
  options.mesh.project_to_surface = !no_projection;
  const std::vector<VoxMeshError> errors = MeasureVoxMeshErrors(options);
  WriteVoxMeshErrors(options, errors);
  if (!picture.empty()) WriteVoxMeshPicture(options, errors, picture);
  double worst = 0.0, sum = 0.0;
  for (const VoxMeshError& e : errors) {
    worst = std::max(worst, e.chamfer_l1 / e.diagonal);
    sum += e.chamfer_l1 / e.diagonal;
  }
  std::printf(
      "%zu models: Chamfer-L1 mean %.2f%%, worst %.2f%% of the box diagonal (%s/mesh_error.md)\n",
      errors.size(), 100.0 * sum / errors.size(), 100.0 * worst, options.out.c_str());
  return 0;
}

int RunLibraryIndex(int argc, char** argv) {
  CadPoolIndexOptions options;
  options.models_dir = FindModelsDir();
  CLI::App app(
      "Hash, sample and embed every model of a CAD library once (retrieval descriptors, SEM "
      "vectors, OCAM's CAD points) into <library>/caoa_index, which `caoa align` reads",
      "caoa library index");
  app.add_option("--library", options.library, "CAD library root (ShapeNet layout)")->required();
  app.add_option("--models", options.models_dir, "weights folder (default: the shipped models)");
  app.add_option("--threads", options.num_threads, "LibTorch threads (0 = all cores)");
  if (const int code = ParseCommandOptions(&app, argc, argv); code >= 0) return code;
  if (options.models_dir.empty()) options.models_dir = DefaultModelsDir();
  const CadPoolIndexReport report = BuildCadPoolIndex(options);
  std::printf("indexed %d models in %.1f s (%d unreadable) into %s\n", report.info.models,
              report.info.build_seconds, report.unreadable, report.index_dir.c_str());
  return 0;
}

int RunLibrary(int argc, char** argv) {
  // New kinds go into this table.
  static const std::vector<Command> kKinds = {
      {"import-vox", "Mesh the real Scan2CAD CAD pool (.vox) into a CAD library",
       RunLibraryImportVox},
      {"mesh-error", "Error of the pool's meshes against real meshes of the same models",
       RunLibraryMeshError},
      {"label", "Symmetry labels and splits from Scan2CAD annotations into the caoa index",
       RunLibraryLabel},
      {"index", "Embed every model once for `caoa align` (<library>/caoa_index)", RunLibraryIndex},
  };
  return RunSubcommand("library", kKinds, argc, argv);
}

}  // namespace caoa
