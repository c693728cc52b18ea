#include "caoa/exe/library_command.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>
#include <vector>

#include "caoa/exe/commands.h"
#include "caoa/io/cad_labels.h"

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

int RunLibrary(int argc, char** argv) {
  // New kinds (e.g. import-vox) go into this table.
  static const std::vector<Command> kKinds = {
      {"label", "Symmetry labels and splits from Scan2CAD annotations into the caoa index",
       RunLibraryLabel},
  };
  return RunSubcommand("library", kKinds, argc, argv);
}

}  // namespace caoa
