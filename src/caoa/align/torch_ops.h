// LibTorch building blocks of the alignment networks (internal: included only by the *_net.cc
// files and tests, since torch/torch.h is slow to compile): boundary checks, the Chamfer loss,
// the SO(3) projection, checkpoints and the shared training loop.
#pragma once

#include <torch/torch.h>

#include <functional>
#include <string>
#include <vector>

#include "caoa/align/training_log.h"
#include "caoa/geometry/types.h"
#include "caoa/util/progress.h"

namespace caoa {

// Throws caoa::Error unless `tensor` is a defined float32 CPU tensor of the given shape (-1 = any
// size in that dimension).
void CheckTensor(const torch::Tensor& tensor, const std::vector<int64_t>& shape,
                 const std::string& name);

// [N, 3] float32 copy of the points.
torch::Tensor PointsToTensor(const Points& points);
// [B, N, 3] from B sets of N points each.
torch::Tensor StackPoints(const std::vector<Points>& sets);

// The paper's Eq. (chamfer_loss) per batch element, with squared distances:
//   mean_a min_b |a - b|^2 + mean_b min_a |a - b|^2,  a: [B, N, 3], b: [B, M, 3] -> [B].
// Uses the full squared-distance matrix (B x N x M): meant for N, M up to ~2k.
torch::Tensor ChamferLoss(const torch::Tensor& a, const torch::Tensor& b);

// Projects [B, 3, 3] matrices onto SO(3) by SVD ("special orthogonalisation"): M = U S V^T ->
// U diag(1, 1, det(U V^T)) V^T, the closest rotation in the Frobenius norm. Why SVD rather than
// 6D Gram-Schmidt: it uses all nine outputs of the rotation head symmetrically (Gram-Schmidt
// ignores the third column and favours the first), it is exactly the identity on rotations, and
// Levinson et al. (2020) found it more accurate for regression. Autograd through torch's SVD is
// unstable where singular values coincide (near every rotation, i.e. at convergence), so the
// backward pass is the closed form of the polar factor's derivative:
//   dL/dM = U Y V^T,  Y_ij = (X_ij - X_ji) / (s_i + s_j),  X = U^T (dL/dR) V,
// with s the singular values after the sign correction (finite unless M is near singular).
torch::Tensor ProjectToSO3(const torch::Tensor& matrices);

void SetLearningRate(torch::optim::Optimizer* optimizer, double learning_rate);

// A hex digest of the module's parameters and buffers (names the weights in embedding caches).
std::string ModuleFingerprint(torch::nn::Module& module);

// Checkpoint: the network's configuration (a vector of numbers, so that Load can rebuild it),
// weights, optionally the optimizer state, and the number of finished epochs. Written to a
// temporary name and renamed (util/file.h), so a killed job leaves the previous checkpoint.
void SaveCheckpoint(const std::string& path, const std::string& network_kind,
                    const std::vector<double>& config, torch::nn::Module& module,
                    torch::optim::Optimizer* optimizer, int epoch);
// The configuration stored in a checkpoint; throws InputError when it is missing, unreadable or
// of another network kind.
std::vector<double> ReadCheckpointConfig(const std::string& path, const std::string& network_kind);
// Loads the weights (and the optimizer state when given); returns the finished epochs.
int LoadCheckpoint(const std::string& path, torch::nn::Module& module,
                   torch::optim::Optimizer* optimizer);

// What the shared loop asks of a network.
struct TrainingHooks {
  // Runs one epoch of optimisation steps and returns the mean training loss; advance the
  // progress bar once per step.
  std::function<double(int epoch, Progress* progress)> train_epoch;
  // Validation loss and metrics (may be empty: the loss is then NaN).
  std::function<void(EpochRecord* record)> validate;
  size_t steps_per_epoch = 0;
};

// Cosine learning rate per epoch, Progress with loss / rate / ETA, CSV + PNG log, an atomic
// checkpoint after every epoch and resume from it. Returns the whole history (resumed epochs
// included).
std::vector<EpochRecord> RunTrainingLoop(const TrainLoopOptions& options,
                                         const std::string& name, const std::string& network_kind,
                                         const std::vector<double>& config,
                                         torch::nn::Module& module,
                                         torch::optim::Optimizer& optimizer,
                                         const TrainingHooks& hooks);

}  // namespace caoa
