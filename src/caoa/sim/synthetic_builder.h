// The synthetic completion datasets as files: one shard of SN-Indoor, PCN, ShapeNet-55 or
// ShapeNet-34 samples (sn_indoor.h, synthetic_dataset.h) generated from a CAD library in the
// ShapeNet layout (simulated or real ShapeNet), written with dataset/storage.h
// (`caoa dataset sn-indoor | pcn | shapenet55 | shapenet34`).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "caoa/dataset/sample.h"
#include "caoa/io/cad_labels.h"
#include "caoa/util/shard.h"

namespace caoa {

struct SyntheticDatasetOptions {
  DatasetKind kind = DatasetKind::kSnIndoor;
  std::string cad_root;  // CAD library (ShapeNet layout).
  std::string out_dir;
  std::string name;                   // `caoa dataset` gives the kind's name without '-'.
  std::string difficulty = "medium";  // SN-Indoor and ShapeNet-55/34 crops: easy|medium|hard.
  uint64_t seed = 7;
  Shard shard;
  bool resume = false;  // Keep a complete shard built with the same options and seed.
  int max_models = 0;   // 0 = every model of the library.
  int views = 0;        // 0 = the generator's default views per model.
  // Labels and splits of the library's models (io/cad_labels.h; "" = as listed). A model's samples
  // are "train" samples when it is a train model, "test" samples otherwise (val and test models,
  // and unlabelled ones, are held out).
  CadLabelOptions labels;
  void Check() const;  // Throws InputError.
};

// Builds one shard; returns the number of samples written (0 when --resume keeps a complete
// shard). A library model that cannot be read, or that no view sees, is skipped with a warning.
size_t BuildSyntheticDataset(const SyntheticDatasetOptions& options);

}  // namespace caoa
