#include "detector/inference.h"

#include <algorithm>

namespace graspflow::detector {

std::vector<mixed::Detection> detections_from(const torch::Tensor& raw, const DetectorConfig& config, double scale,
                                              const DetectOptions& options) {
  const DecodedBoxes d = decode(raw, config);
  const auto [best_kind_p, best_kind] = d.kinds.max(-1);
  const torch::Tensor score = (d.objectness * best_kind_p).flatten().contiguous();
  const torch::Tensor keep = (score >= options.score_threshold).nonzero().flatten();
  const auto flat = [&](const torch::Tensor& t) { return t.flatten().index_select(0, keep).contiguous(); };
  const torch::Tensor x = flat(d.x), y = flat(d.y), w = flat(d.w), h = flat(d.h), theta = flat(d.theta);
  const torch::Tensor s = score.index_select(0, keep), k = best_kind.flatten().index_select(0, keep).contiguous();
  std::vector<mixed::Detection> out;
  const int64_t n = keep.size(0);
  out.reserve(static_cast<size_t>(n));
  const float *px = x.data_ptr<float>(), *py = y.data_ptr<float>(), *pw = w.data_ptr<float>(), *ph = h.data_ptr<float>(),
              *pt = theta.data_ptr<float>(), *ps = s.data_ptr<float>();
  const int64_t* pk = k.data_ptr<int64_t>();
  for (int64_t i = 0; i < n; ++i) {
    mixed::Detection det;
    det.box = rotated_box::canonical({px[i] * scale, py[i] * scale, pw[i] * scale, ph[i] * scale, pt[i]});
    det.kind = static_cast<mixed::ObjectKind>(pk[i]);
    det.score = ps[i];
    out.push_back(det);
  }
  std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.score > b.score; });
  return suppress(std::move(out), options);
}

std::vector<mixed::Detection> suppress(std::vector<mixed::Detection> sorted, const DetectOptions& options) {
  std::vector<mixed::Detection> kept;
  for (const mixed::Detection& d : sorted) {
    if (static_cast<int>(kept.size()) >= options.max_detections) break;
    bool overlaps_better = false;
    for (const mixed::Detection& k : kept)
      if (rotated_box::overlap(options.nms_measure, d.box, k.box) > options.nms_overlap) {
        overlaps_better = true;
        break;
      }
    if (!overlaps_better) kept.push_back(d);
  }
  return kept;
}

std::vector<mixed::Detection> detect(RotatedYolo& net, const cv::Mat& bgr, const cv::Mat& depth_m,
                                     const DetectOptions& options) {
  torch::NoGradGuard no_grad;  // per thread: the stage's workers each set their own
  const torch::Tensor raw = net->forward(make_input(bgr, depth_m, net->config));
  return detections_from(raw[0], net->config, static_cast<double>(bgr.cols) / net->config.input_width, options);
}

}  // namespace graspflow::detector
