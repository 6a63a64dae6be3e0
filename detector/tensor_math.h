// The overlap measures of rotated_box/overlap.h on libtorch's tensors: one element per box pair,
// differentiable, for the losses L_GArIoU and L_GRIoU that the training minimises.
#pragma once

#include <torch/torch.h>

#include "rotated_box/overlap.h"

namespace graspflow::rotated_box {

template <>
struct Math<torch::Tensor> {
  static torch::Tensor max(const torch::Tensor& a, const torch::Tensor& b) { return torch::maximum(a, b); }
  static torch::Tensor min(const torch::Tensor& a, const torch::Tensor& b) { return torch::minimum(a, b); }
  static torch::Tensor cos(const torch::Tensor& a) { return torch::cos(a); }
  static torch::Tensor sin(const torch::Tensor& a) { return torch::sin(a); }
  static torch::Tensor abs(const torch::Tensor& a) { return torch::abs(a); }
  // Rounding has no gradient: the angle's fold to [-pi/2, pi/2] is a constant shift.
  static torch::Tensor round(const torch::Tensor& a) { return torch::round(a).detach(); }
};

using TensorBoxes = BoxOf<torch::Tensor>;

}  // namespace graspflow::rotated_box
