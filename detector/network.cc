#include "detector/network.h"

#include <algorithm>
#include <mutex>

#include <opencv2/imgproc.hpp>

namespace graspflow::detector {

namespace nn = torch::nn;

RotatedYoloImpl::RotatedYoloImpl(const DetectorConfig& c) : config(c) {
  const int channels[] = {4, 24, 48, 48, 96, 96, 192, 192, 192};
  const int strides[] = {2, 2, 1, 2, 1, 2, 1, 1};
  for (int i = 0; i < 8; ++i) {
    backbone->push_back(nn::Conv2d(nn::Conv2dOptions(channels[i], channels[i + 1], 3).stride(strides[i]).padding(1).bias(false)));
    backbone->push_back(nn::BatchNorm2d(channels[i + 1]));
    backbone->push_back(nn::LeakyReLU(nn::LeakyReLUOptions().negative_slope(0.1)));
  }
  register_module("backbone", backbone);
  const int anchors = static_cast<int>(config.anchor_deg.size());
  head = register_module("head", nn::Conv2d(nn::Conv2dOptions(192, anchors * config.outputs_per_anchor(), 1)));
  // Objectness starts low (a pile has a handful of objects in 2700 predictions), as in
  // RetinaNet's prior: sigma(-4.6) = 0.01.
  torch::NoGradGuard no_grad;
  auto bias = head->bias.view({anchors, config.outputs_per_anchor()});
  bias.zero_();
  bias.select(1, 5).fill_(-4.6);
}

torch::Tensor RotatedYoloImpl::forward(const torch::Tensor& input) {
  const torch::Tensor out = head->forward(backbone->forward(input));  // [B, A * K, H, W]
  const int64_t b = out.size(0), h = out.size(2), w = out.size(3);
  const int64_t a = static_cast<int64_t>(config.anchor_deg.size()), k = config.outputs_per_anchor();
  return out.view({b, a, k, h, w}).permute({0, 3, 4, 1, 2}).contiguous();
}

DecodedBoxes decode(const torch::Tensor& raw, const DetectorConfig& c) {
  const int64_t h = raw.size(-4), w = raw.size(-3);
  const auto options = raw.options();
  // The cell offsets (c_x, c_y), broadcast over [H, W, A].
  const torch::Tensor cx = torch::arange(w, options).view({1, w, 1});
  const torch::Tensor cy = torch::arange(h, options).view({h, 1, 1});
  const torch::Tensor anchors = torch::tensor(c.anchor_deg, options) * (CV_PI / 180);
  DecodedBoxes d;
  d.x = (torch::sigmoid(raw.select(-1, 0)) + cx) * c.stride;
  d.y = (torch::sigmoid(raw.select(-1, 1)) + cy) * c.stride;
  // exp of at most e^4: a first step's wild output does not overflow the loss.
  d.w = c.prior_w * torch::exp(raw.select(-1, 2).clamp(-4, 4));
  d.h = c.prior_h * torch::exp(raw.select(-1, 3).clamp(-4, 4));
  if (c.angle_offset)
    d.theta = anchors + (torch::sigmoid(raw.select(-1, 4)) - 0.5) * (20 * CV_PI / 180);
  else
    d.theta = anchors.expand_as(d.x);
  d.objectness = torch::sigmoid(raw.select(-1, 5));
  d.kinds = torch::sigmoid(raw.narrow(-1, 6, c.kinds));
  return d;
}

torch::Tensor make_input(const cv::Mat& bgr, const cv::Mat& depth_m, const DetectorConfig& c) {
  CV_Assert(bgr.type() == CV_8UC3 && depth_m.type() == CV_32F && bgr.size() == depth_m.size());
  const cv::Size size(c.input_width, c.input_height);
  cv::Mat colour, depth;
  cv::resize(bgr, colour, size, 0, 0, cv::INTER_AREA);
  cv::resize(depth_m, depth, size, 0, 0, cv::INTER_NEAREST);  // holes stay holes
  // The table's distance: the median of the readings.
  std::vector<float> readings;
  readings.reserve(static_cast<size_t>(depth.total()));
  for (int y = 0; y < depth.rows; ++y)
    for (int x = 0; x < depth.cols; ++x)
      if (const float z = depth.at<float>(y, x); z > 0) readings.push_back(z);
  float table = 0;
  if (!readings.empty()) {
    std::nth_element(readings.begin(), readings.begin() + static_cast<long>(readings.size() / 2), readings.end());
    table = readings[readings.size() / 2];
  }
  torch::Tensor input = torch::empty({1, 4, c.input_height, c.input_width});
  auto a = input.accessor<float, 4>();
  for (int y = 0; y < size.height; ++y) {
    const cv::Vec3b* row = colour.ptr<cv::Vec3b>(y);
    const float* z = depth.ptr<float>(y);
    for (int x = 0; x < size.width; ++x) {
      for (int ch = 0; ch < 3; ++ch) a[0][ch][y][x] = row[x][ch] / 255.0f - 0.5f;
      a[0][3][y][x] = z[x] > 0 ? (table - z[x]) / 0.1f : 0.0f;
    }
  }
  return input;
}

namespace {
constexpr int kModelVersion = 1;
}  // namespace

Status save_model(const std::string& path, RotatedYolo& net) {
  try {
    torch::serialize::OutputArchive archive;
    net->save(archive);
    const DetectorConfig& c = net->config;
    archive.write("graspflow_model", torch::IValue(std::string("rotated_yolo")));
    archive.write("version", torch::IValue(static_cast<int64_t>(kModelVersion)));
    archive.write("input_width", torch::IValue(static_cast<int64_t>(c.input_width)));
    archive.write("input_height", torch::IValue(static_cast<int64_t>(c.input_height)));
    archive.write("stride", torch::IValue(static_cast<int64_t>(c.stride)));
    archive.write("anchor_deg", torch::IValue(c.anchor_deg));
    archive.write("prior_w", torch::IValue(c.prior_w));
    archive.write("prior_h", torch::IValue(c.prior_h));
    archive.write("angle_offset", torch::IValue(c.angle_offset));
    archive.write("kinds", torch::IValue(static_cast<int64_t>(c.kinds)));
    archive.write("loss", torch::IValue(c.loss));
    archive.write("measure", torch::IValue(c.measure));
    archive.save_to(path);
  } catch (const c10::Error& e) {
    return Status::error(path + ": cannot write the model: " + e.what_without_backtrace());
  }
  return Status::ok();
}

Result<RotatedYolo> load_model(const std::string& path) {
  try {
    torch::serialize::InputArchive archive;
    archive.load_from(path);
    torch::IValue v;
    if (!archive.try_read("graspflow_model", v) || v.toStringRef() != "rotated_yolo")
      return Status::error(path + ": not a rotated-box detector of graspflow (graspflow detector train writes them)");
    archive.read("version", v);
    if (v.toInt() != kModelVersion)
      return Status::error(path + ": model version " + std::to_string(v.toInt()) + ", this graspflow reads version " +
                           std::to_string(kModelVersion));
    DetectorConfig c;
    archive.read("input_width", v), c.input_width = static_cast<int>(v.toInt());
    archive.read("input_height", v), c.input_height = static_cast<int>(v.toInt());
    archive.read("stride", v), c.stride = static_cast<int>(v.toInt());
    archive.read("anchor_deg", v), c.anchor_deg = v.toDoubleVector();
    archive.read("prior_w", v), c.prior_w = v.toDouble();
    archive.read("prior_h", v), c.prior_h = v.toDouble();
    archive.read("angle_offset", v), c.angle_offset = v.toBool();
    archive.read("kinds", v), c.kinds = static_cast<int>(v.toInt());
    archive.read("loss", v), c.loss = v.toStringRef();
    archive.read("measure", v), c.measure = v.toStringRef();
    RotatedYolo net(c);
    net->load(archive);
    net->eval();
    return net;
  } catch (const c10::Error& e) {
    return Status::error(path + ": cannot read the model: " + e.what_without_backtrace());
  }
}

void use_one_torch_thread() {
  static std::once_flag once;
  std::call_once(once, [] {
    at::set_num_threads(1);
    at::set_num_interop_threads(1);
  });
}

}  // namespace graspflow::detector
