// CAPCM inference: a trained completion network behind a torch-free interface.
//
//   CapcmModel model = CapcmModel::Load("out/capcm/weights.pt");
//   Points completed = model.Complete(sample.object, sample.context);  // scan frame, 2,048 points
//
// The weights file holds the network options and parameters only (the training checkpoint, with
// optimizer state, is a separate file; see train.h).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "caoa/capcm/capcm_options.h"
#include "caoa/geometry/types.h"

namespace caoa {

struct CompletionInput {
  Points object;   // Partial object (at least one point).
  Points context;  // Surrounding points; may be empty (ignored when the model has no context).
};

class CapcmModel {
 public:
  // A randomly initialised network (torch::manual_seed(seed) first, so equal seeds give equal
  // weights). Throws InputError on invalid options.
  static CapcmModel Create(const CapcmNetworkOptions& options, uint64_t seed);
  // Reads a weights file written by Save(); throws InputError when it is missing or malformed.
  static CapcmModel Load(const std::string& path);

  CapcmModel(CapcmModel&&) noexcept;
  CapcmModel& operator=(CapcmModel&&) noexcept;
  ~CapcmModel();

  // Atomically writes options and parameters.
  void Save(const std::string& path) const;
  const CapcmNetworkOptions& options() const;
  int64_t NumParameters() const;

  // Completed object (options().output_points() points) in the frame of the inputs. Inputs are
  // resampled to the network's fixed sizes with a fixed seed, so the result is deterministic.
  // Throws caoa::Error when the object is empty or has a non-finite coordinate.
  Points Complete(const Points& object, const Points& context = {}) const;
  // The same for several objects at once, in one network call.
  std::vector<Points> CompleteBatch(const std::vector<CompletionInput>& inputs) const;

  struct Impl;
  Impl& impl() { return *impl_; }  // For the trainer (capcm/model_internal.h).
  const Impl& impl() const { return *impl_; }

 private:
  explicit CapcmModel(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace caoa
