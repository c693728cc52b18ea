// LibTorch building blocks of the alignment networks (internal: included only by the *_net.cc
// files and tests, since torch/torch.h is slow to compile): the SO(3) projection. Checks, the
// Chamfer kernel, checkpoints and the training loop are nn/'s (tensor_util.h, point_ops.h,
// checkpoint.h, train_loop.h).
#pragma once

#include <torch/torch.h>

#include "caoa/nn/tensor_util.h"

namespace caoa {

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

}  // namespace caoa
