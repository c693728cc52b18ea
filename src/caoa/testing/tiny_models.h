// Tiny but trained versions of every network of `caoa align`, for tests and smoke runs: a few
// epochs on the S2C-Completion samples of a (tiny) simulated world, written in the layout of the
// shipped models folder (models/README.md). They align nothing well; they exercise every code
// path (loading, batching, caching, outputs, evaluation) with real trained weights in seconds.
#pragma once

#include <string>

namespace caoa {

struct TinyModelOptions {
  std::string dataset_dir;   // An S2C-Completion dataset (dataset/storage.h) ...
  std::string dataset_name;  // ... of the world whose library is `library`.
  std::string library;       // CAD library root of that world.
  std::string out_dir;       // Receives capcm.pt, capcm_no_context.pt, retrieval.pt, sem.pt,
                             // ocam.pt, ocam_no_sem.pt, ocam_no_completion_no_sem.pt.
  int epochs = 2;
  uint64_t seed = 1;
  int num_threads = 1;
  void Check() const;  // Throws InputError.
};

void TrainTinyModels(const TinyModelOptions& options);

}  // namespace caoa
