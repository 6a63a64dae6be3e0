// Source 004's detector: YOLOv3 extended with rotated boxes (section III-B, Fig. 2, Eq. 1 to 5)
// on an RGB-D input, small enough to train on two CPU cores.
//
// The backbone is eight 3x3 convolutions (batch norm, leaky ReLU 0.1, as Darknet's), four of them
// of stride 2, from 4 channels to 192: a stride of 16, so a 320 x 240 input gives a 20 x 15 grid
// and each cell sees about 180 px of it (the largest objects are about 70 px long at that size).
// About a million weights (4 MB); no pretrained weights exist for a 4-channel input, and a
// Darknet-53 or even YOLOv3-tiny (8.7 M weights, 5.6 GFLOP at 416 px) would take days to train
// here and miss the 50 ms a frame on one core. One scale, not YOLOv3's three: the objects of a
// pile seen from 75 cm span a factor of four in size, not a hundred.
//
// The head: per cell, one prediction per rotational anchor (source 004: 10, 30, ..., 170
// degrees), each (t_x, t_y, t_w, t_h, t_theta, t_o, t_c for each kind):
//   b_x = (sigma(t_x) + c_x) * stride        (Eq. 1)
//   b_y = (sigma(t_y) + c_y) * stride        (Eq. 2)
//   b_w = p_w exp(t_w)                       (Eq. 3)
//   b_h = p_h exp(t_h)                       (Eq. 4)
//   b_theta = p_theta                        (Eq. 5), or, with `angle_offset` (this project's
//           extension, on by default), p_theta + (sigma(t_theta) - 1/2) * 20 degrees: within
//           the anchor's own 20 degrees, so that a box 10 degrees from every anchor is not
//           capped at RIoU 1 - sin 10 = 0.83
// and the score sigma(t_o) * sigma(t_c). (p_w, p_h) are the training set's median long and
// short sides, one prior for all nine angles (docs/mixed-piles.md).
//
// The input: B, G, R over 255 minus 1/2, and the height above the scene's median depth (the
// table, which fills most of the view) in 10 cm units, 0 where the sensor has no reading; the
// image is resized to the network's input size first.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <torch/torch.h>

#include "engine/diagnostics.h"
#include "mixed/pile.h"
#include "rotated_box/box.h"

namespace graspflow::detector {

struct DetectorConfig {
  int input_width = 320, input_height = 240;
  int stride = 16;
  std::vector<double> anchor_deg{10, 30, 50, 70, 90, 110, 130, 150, 170};
  double prior_w = 40, prior_h = 20;  ///< px of the network's input
  bool angle_offset = true;
  int kinds = mixed::kObjectKinds;
  /// How it was trained (graspflow detector train's --loss and the measure that chose anchors),
  /// kept in the model file for graspflow detector eval's Table 1; empty for an untrained one.
  std::string loss, measure;
  int outputs_per_anchor() const { return 6 + kinds; }
  int grid_width() const { return input_width / stride; }
  int grid_height() const { return input_height / stride; }
};

struct RotatedYoloImpl : torch::nn::Module {
  explicit RotatedYoloImpl(const DetectorConfig& config);
  /// [B, 4, H, W] -> [B, H/16, W/16, anchors, 6 + kinds], the raw t's.
  torch::Tensor forward(const torch::Tensor& input);

  DetectorConfig config;
  torch::nn::Sequential backbone;
  torch::nn::Conv2d head{nullptr};
};
TORCH_MODULE(RotatedYolo);

/// Eq. 1 to 5 on raw outputs [..., H, W, A, 6 + kinds] (the leading dimensions kept): boxes in
/// px of the network's input, as tensors [..., H, W, A] each.
struct DecodedBoxes {
  torch::Tensor x, y, w, h, theta, objectness;  ///< objectness: sigma(t_o)
  torch::Tensor kinds;                          ///< [..., H, W, A, kinds]: sigma(t_c)
};
DecodedBoxes decode(const torch::Tensor& raw, const DetectorConfig& config);

/// The network's input from a colour image (CV_8UC3) and its depth (CV_32F metres, 0 for no
/// reading) of the same size: [1, 4, input_height, input_width].
torch::Tensor make_input(const cv::Mat& bgr, const cv::Mat& depth_m, const DetectorConfig& config);

/// The model file: the weights, and the config as named values beside them (one libtorch archive).
Status save_model(const std::string& path, RotatedYolo& net);
Result<RotatedYolo> load_model(const std::string& path);

/// libtorch's own threads off: one intra-op thread, so that the engine's workers own the cores.
/// Called once before the first tensor operation; later calls do nothing.
void use_one_torch_thread();

}  // namespace graspflow::detector
