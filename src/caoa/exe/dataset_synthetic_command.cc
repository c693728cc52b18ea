// `caoa dataset sn-indoor | pcn | shapenet55 | shapenet34`: synthetic completion datasets from a
// CAD library in the ShapeNet layout (simulated or real ShapeNet).
#include <CLI/CLI.hpp>

#include "caoa/exe/commands.h"
#include "caoa/exe/library_command.h"
#include "caoa/sim/synthetic_builder.h"
#include "caoa/util/check.h"

namespace caoa {

int RunDatasetSynthetic(DatasetKind kind, int argc, char** argv) {
  SyntheticDatasetOptions options;
  options.kind = kind;
  std::string shard = "0/1";
  CLI::App app(StrCat("Synthetic completion dataset (", DatasetKindName(kind), ")"),
               StrCat("caoa dataset ", DatasetKindName(kind)));
  app.add_option("--cad", options.cad_root, "CAD library in the ShapeNet layout")->required();
  app.add_option("--out", options.out_dir, "dataset folder")->required();
  app.add_option("--name", options.name, "dataset name (default: the kind without '-')");
  // PCN's partials are whole depth views, with no crop to grade (as in PCN itself): the option
  // exists only for the kinds whose crops it sets, so that `pcn --difficulty` is a usage error
  // rather than accepted and ignored.
  if (kind != DatasetKind::kPcn) {
    app.add_option("--difficulty", options.difficulty,
                   "share of the points cropped: easy 25% | medium 50% | hard 75%")
        ->check(CLI::IsMember({"easy", "medium", "hard"}));
  }
  app.add_option("--seed", options.seed, "seed");
  app.add_option("--shard", shard, "i/N: only models k with k mod N == i");
  app.add_flag("--resume", options.resume, "keep a complete shard with the same options");
  app.add_option("--max-models", options.max_models, "use only the first N models (0 = all)");
  app.add_option("--views", options.views, "views per model (0 = the generator's default)");
  AddCadLabelOptions(&app, &options.labels);
  if (const int code = ParseCommandOptions(&app, argc, argv); code >= 0) return code;
  options.shard = ParseShard(shard);
  if (options.name.empty()) {
    for (char c : std::string(DatasetKindName(kind))) {
      if (c != '-') options.name += c;
    }
  }
  BuildSyntheticDataset(options);
  return 0;
}

}  // namespace caoa
