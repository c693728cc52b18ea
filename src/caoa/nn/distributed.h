// Data-parallel training on PyTorch's own c10d (torch-free header): one process per rank, a
// store for the rendezvous (TCPStore at MASTER_ADDR:MASTER_PORT, or a FileStore on a shared
// file), the Gloo process group for the collectives (the engine of PyTorch's
// DistributedDataParallel on CPUs; a CUDA build would construct ProcessGroupNCCL in its place).
//
// Every rank runs the same training with the same seed: the epoch's sample order is the same on
// all ranks, each global batch of B samples is cut into world_size contiguous parts (rank r takes
// part r), each rank computes the mean loss over its part, and AverageGradients makes every
// rank's gradients the mean over the whole global batch before the optimizer step. The result
// equals one process with batch B up to the order of float sums. With world_size 1 nothing is
// connected and nothing is changed: outputs are byte-identical to a run without this layer.
// docs/distributed.md shows how to start it (torchrun-style environment, one command per node).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace torch {
namespace nn {
class Module;
}
namespace optim {
class Optimizer;
}
}  // namespace torch

namespace caoa {

struct DistributedOptions {
  int rank = 0;        // This process (RANK, --rank); 0 writes every file.
  int world_size = 1;  // Processes (WORLD_SIZE, --world-size); 1: no process group.
  // Rendezvous: TCPStore served by rank 0 at master_addr:master_port (MASTER_ADDR, MASTER_PORT,
  // torchrun's defaults), unless init_file names a FileStore file that every rank can reach.
  std::string master_addr = "127.0.0.1";
  int master_port = 29500;
  std::string init_file;
  // A collective (or the rendezvous) that waits longer fails with an error naming the rank: a
  // dead peer is reported at once ("connection closed by peer"), a hung one after this. Long
  // enough for rank 0's validation, which the others wait out (PyTorch's default: 30 min).
  double timeout_s = 1800.0;
  // Gradients are flattened into buckets of at most this many bytes (DDP's default: 25 MB).
  int64_t bucket_bytes = 25ll << 20;

  bool enabled() const { return world_size > 1; }
  bool is_main() const { return rank == 0; }
  void Check() const;  // Throws InputError.
};

// Fills the options from the environment as torchrun sets it: RANK, WORLD_SIZE, MASTER_ADDR,
// MASTER_PORT (each only when set). Throws InputError naming the variable on a malformed value.
void ApplyLauncherEnvironment(DistributedOptions* options);

// Where one global batch lies in the epoch's order and which part of it is this rank's.
struct BatchShard {
  size_t begin = 0, end = 0;              // The global batch: positions [begin, end).
  size_t local_begin = 0, local_end = 0;  // This rank's part (may be empty on a short batch).
  size_t global_size() const { return end - begin; }
  size_t local_size() const { return local_end - local_begin; }
};

// The global batches of `batch_size` over `num_samples` positions (the last one shorter) and
// rank's part of each: part r of a batch of n is [n*r/W, n*(r+1)/W). Over all ranks every
// position is taken exactly once per epoch.
std::vector<BatchShard> ShardBatches(size_t num_samples, size_t batch_size, int rank,
                                     int world_size);

// Bytes and time of the collectives so far (measurements for docs/distributed.md).
struct CommunicationStats {
  int64_t gradient_reductions = 0;
  int64_t buckets = 0;
  int64_t bytes_reduced = 0;  // Payload of the all-reduces (what each rank contributes).
  double seconds = 0.0;       // Wall time inside AverageGradients (flatten, all-reduce, copy).
};

// The process group of one training run. Construction connects every rank (blocking until all
// have joined or the timeout passed); with world_size 1 it connects nothing and every call is a
// no-op that leaves its arguments untouched.
class DataParallel {
 public:
  explicit DataParallel(const DistributedOptions& options = {});
  ~DataParallel();
  DataParallel(const DataParallel&) = delete;
  DataParallel& operator=(const DataParallel&) = delete;

  int rank() const { return options_.rank; }
  int world_size() const { return options_.world_size; }
  bool is_main() const { return options_.rank == 0; }
  bool enabled() const { return options_.enabled(); }

  // The epoch's batches for this rank (ShardBatches with this group's rank and size).
  std::vector<BatchShard> Batches(size_t num_samples, size_t batch_size) const;

  // Parameters and buffers of `module` from rank 0 to all.
  void BroadcastModule(torch::nn::Module& module);
  // `bytes` of rank 0 to all (sizes may differ before).
  void BroadcastBytes(std::string* bytes);
  // Module and optimizer state of rank 0 to all (after rank 0 resumed a checkpoint).
  void BroadcastTrainingState(torch::nn::Module& module, torch::optim::Optimizer& optimizer);

  // Call after backward() of the mean loss over this rank's `local_count` samples of a global
  // batch of `global_count`: afterwards every rank holds the gradient of the mean loss over the
  // global batch (sum over ranks of grad * local / global), in buckets of bucket_bytes. A
  // parameter without a gradient on this rank counts as zero.
  void AverageGradients(torch::nn::Module& module, size_t local_count, size_t global_count);

  // Sums over ranks (losses and counts of an epoch).
  std::vector<double> Sum(std::vector<double> values);
  // The mean over all ranks' samples: Sum(local_sum) / Sum(local_count) (NaN without samples).
  double GlobalMean(double local_sum, double local_count);
  void Barrier();

  const CommunicationStats& stats() const { return stats_; }

 private:
  struct Group;
  DistributedOptions options_;
  std::unique_ptr<Group> group_;
  CommunicationStats stats_;
};

}  // namespace caoa
