#include "caoa/align/torch_ops.h"

#include "caoa/util/check.h"

namespace caoa {

namespace {

// Sign-corrected SVD: M = U diag(s) V^T with U V^T a proper rotation (det +1).
struct SignedSvd {
  torch::Tensor u, s, v;
};

SignedSvd ComputeSignedSvd(const torch::Tensor& matrices) {
  auto [u, s, vh] = torch::linalg_svd(matrices, /*full_matrices=*/false);
  torch::Tensor v = vh.transpose(1, 2);
  const torch::Tensor sign = torch::sign(torch::linalg_det(torch::bmm(u, vh)));
  // Flip the last column of U and the last singular value where U V^T is a reflection.
  torch::Tensor flip = torch::ones_like(s);
  flip.select(1, 2).copy_(torch::where(sign < 0, -torch::ones_like(sign), torch::ones_like(sign)));
  u = u * flip.unsqueeze(1);
  s = s * flip;
  return {u, s, v};
}

class So3Projection : public torch::autograd::Function<So3Projection> {
 public:
  static torch::Tensor forward(torch::autograd::AutogradContext* context,
                               const torch::Tensor& matrices) {
    const SignedSvd svd = ComputeSignedSvd(matrices);
    context->save_for_backward({svd.u, svd.s, svd.v});
    return torch::bmm(svd.u, svd.v.transpose(1, 2));
  }

  static torch::autograd::tensor_list backward(torch::autograd::AutogradContext* context,
                                               torch::autograd::tensor_list grad_outputs) {
    const auto saved = context->get_saved_variables();
    const torch::Tensor& u = saved[0];
    const torch::Tensor& s = saved[1];
    const torch::Tensor& v = saved[2];
    const torch::Tensor x = torch::bmm(torch::bmm(u.transpose(1, 2), grad_outputs[0]), v);
    torch::Tensor denominator = s.unsqueeze(2) + s.unsqueeze(1);
    // Guard against a (near) singular input, where s_i + s_j -> 0.
    denominator = torch::where(denominator.abs() < 1e-6, torch::full_like(denominator, 1e-6),
                               denominator);
    const torch::Tensor y = (x - x.transpose(1, 2)) / denominator;
    return {torch::bmm(torch::bmm(u, y), v.transpose(1, 2))};
  }
};

}  // namespace

torch::Tensor ProjectToSO3(const torch::Tensor& matrices) {
  CheckTensor(matrices, {-1, 3, 3}, "ProjectToSO3 input");
  return So3Projection::apply(matrices);
}

}  // namespace caoa
