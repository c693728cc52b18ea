#include "caoa/sim/synthetic_builder.h"

#include <cstdio>
#include <vector>

#include "caoa/dataset/storage.h"
#include "caoa/io/cad_library.h"
#include "caoa/io/json.h"
#include "caoa/sim/sn_indoor.h"
#include "caoa/sim/synthetic_dataset.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/logging.h"
#include "caoa/util/progress.h"

namespace caoa {

void SyntheticDatasetOptions::Check() const {
  CAOA_CHECK_INPUT(DirectoryExists(cad_root), cad_root, "CAD library folder not found");
  CAOA_CHECK_INPUT(!out_dir.empty(), "--out", "required");
  CAOA_CHECK_INPUT(max_models >= 0 && views >= 0, "--max-models/--views", "must be >= 0");
  ParseDifficulty(difficulty);
  labels.Check();
}

size_t BuildSyntheticDataset(const SyntheticDatasetOptions& options) {
  options.Check();
  const CompletionDifficulty difficulty = ParseDifficulty(options.difficulty);
  CadLabelReport labels;
  std::vector<CadLibraryEntry> entries =
      ListLabelledCadLibrary(options.cad_root, options.labels, &labels);
  CAOA_CHECK_INPUT(!entries.empty(), options.cad_root, "no CAD models");
  if (options.labels.enabled()) std::printf("%s", labels.Summary().c_str());
  if (options.max_models > 0 && static_cast<int>(entries.size()) > options.max_models) {
    entries.resize(options.max_models);
  }
  SnIndoorOptions sn;
  PcnOptions pcn;
  ShapeNetCropOptions crop;
  if (options.views > 0) {
    sn.views_per_model = options.views;
    pcn.views_per_model = options.views;
    crop.views_per_model = options.views;
  }
  std::string generator_json;
  switch (options.kind) {
    case DatasetKind::kSnIndoor:
      generator_json = sn.ToJson();
      break;
    case DatasetKind::kPcn:
      generator_json = pcn.ToJson();
      break;
    default:
      generator_json = crop.ToJson();
      break;
  }
  ShardWriterOptions writer_options;
  writer_options.dir = options.out_dir;
  writer_options.name = options.name;
  writer_options.shard = options.shard;
  writer_options.kind = options.kind;
  writer_options.seed = options.seed;
  Json generator_options = {{"generator", ParseJsonText(generator_json, "generator options")},
                            {"difficulty", options.difficulty},
                            {"models", entries.size()}};
  // Only with labels, so that the manifests of unlabelled builds keep their bytes.
  if (options.labels.enabled()) {
    generator_options["annotations"] = options.labels.annotations;
    generator_options["scannet_meta"] = options.labels.scannet_meta;
  }
  writer_options.options_json = generator_options.dump();
  const std::string manifest = ShardManifestPath(options.out_dir, options.name, options.shard);
  // The seed is recorded beside the options, not in them: a shard of another seed is rebuilt.
  if (options.resume && IsCompleteShard(manifest, writer_options.options_json) &&
      DatasetReader::OpenShard(manifest).shards().front().seed == options.seed) {
    std::printf("%s is complete; kept (--resume)\n", manifest.c_str());
    return 0;
  }
  DatasetShardWriter writer(writer_options);
  size_t owned = 0;
  for (size_t k = 0; k < entries.size(); ++k) owned += options.shard.Owns(k);
  Progress progress(StrCat("dataset ", DatasetKindName(options.kind)), owned);
  int failed_views = 0, unreadable = 0;
  for (size_t k = 0; k < entries.size(); ++k) {
    if (!options.shard.Owns(k)) continue;
    CadModel model;
    std::string reason;
    if (!TryLoadCadModel(entries[k], &model, &reason)) {
      // A broken library file: skipped with a warning, as `caoa align` and `dataset s2c` do.
      ++unreadable;
      LOG(WARNING) << "CAD model " << entries[k].Key() << " skipped: " << reason;
      progress.Advance(1, StrCat(writer.num_samples(), " samples"));
      continue;
    }
    std::vector<CompletionSample> samples;
    try {
      switch (options.kind) {
        case DatasetKind::kSnIndoor:
          samples = GenerateSnIndoorModelSamples(model, k, difficulty, options.seed, sn);
          break;
        case DatasetKind::kPcn:
          samples = GeneratePcnModelSamples(model, k, options.seed, pcn);
          break;
        default:
          samples =
              GenerateShapeNetModelSamples(options.kind, model, k, difficulty, options.seed, crop);
          break;
      }
    } catch (const InputError&) {
      throw;
    } catch (const Error& error) {
      // A model that no view sees (degenerate mesh): counted, reported, the build goes on.
      ++failed_views;
      LOG(WARNING) << entries[k].obj_path << ": skipped: " << error.what();
    }
    for (const CompletionSample& sample : samples) writer.Add(sample);
    progress.Advance(1, StrCat(writer.num_samples(), " samples"));
  }
  progress.Finish();
  const Json report = {{"samples", writer.num_samples()},
                       {"models", owned},
                       {"skipped_models", failed_views},
                       {"unreadable_models", unreadable}};
  writer.Commit(report.dump());
  std::printf("wrote %zu samples of %zu models to %s\n", writer.num_samples(), owned,
              manifest.c_str());
  if (failed_views + unreadable > 0) {
    std::printf("skipped %d models: %d unreadable or without area, %d seen by no view\n",
                failed_views + unreadable, unreadable, failed_views);
  }
  if (writer.num_samples() == 0) std::printf("warning: empty dataset: no sample was written\n");
  return writer.num_samples();
}

}  // namespace caoa
