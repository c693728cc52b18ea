// Readers of the two file layouts written before nn/checkpoint.h's convention (internal to nn:
// pulls in torch/torch.h). They stay so that files already out there, the shipped
// models/caoa/*.pt among them, load unchanged; nothing writes these layouts any more.
//   legacy align (SEM, OCAM, retrieval): "kind" (int64 tensor of the name's bytes), "config"
//     (float64 tensor of the options by position), "epoch" (int64 tensor), "model", optional
//     "optimizer".
//   legacy CAPCM weights: "capcm_weights_version" = 1, "capcm_options/<name>" ints, "net".
//   legacy CAPCM checkpoint: "capcm_checkpoint_version" = 1, the options, "epoch", "seed",
//     "history" (float64 buffer, 6 columns), "net", "optimizer".
#pragma once

#include <torch/torch.h>

#include <string>
#include <vector>

#include "caoa/nn/checkpoint.h"

namespace caoa {

// Fills `header` when the archive (whose top-level names are `keys`) has a legacy layout and
// returns true; false when it has none. Throws InputError naming `path` on a malformed legacy file.
bool ReadLegacyHeader(torch::serialize::InputArchive* archive, const std::vector<std::string>& keys,
                      const std::string& path, CheckpointHeader* header);

// The name of the module's sub-archive in a file of this layout ("model" or "net").
const char* ModelKeyOf(CheckpointLayout layout);

}  // namespace caoa
