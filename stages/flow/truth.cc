#include "stages/flow/truth.h"

#include <cmath>
#include <filesystem>

#include <opencv2/optflow.hpp>

#include "engine/registry.h"
#include "stages/payload/flow.h"
#include "stages/payload/image.h"

namespace graspflow::vision {

namespace fs = std::filesystem;

fs::path true_flow_path(const fs::path& left_image) {
  return left_image.parent_path().parent_path() / "flow" / (left_image.stem().string() + ".flo");
}

Contract TrueFlow::contract() {
  Contract c("flow.truth", "The true flow to the previous frame, read from a simulated data set's flow files");
  c.implements("source 000, section III-B (an ablation: Eq. 1 with exact tracking)");
  c.input<Image>("image", "the camera image, as a window of 2 frames, read from DIR/left/NNNNNN.*");
  c.output<FlowField>("flow", "the true flow to the previous frame; confidence 1 where defined, 0 where NaN");
  return c;
}

Status TrueFlow::process(FrameContext& frame) {
  const auto& images = frame.window("image");
  if (images.size() < 2) return Status::ok();  // the first frame: nothing to flow to
  const Image& cur = images.back().get<Image>();
  if (cur.source.empty()) return Status::error("flow.truth needs images read from files (capture.stereo_dir)");
  const fs::path path = true_flow_path(cur.source);
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    return Status::error(path.string() + ": no such file (write the data set with graspflow synth --flow-truth)");
  FlowField field;
  field.to_previous = cv::readOpticalFlow(path.string());
  if (field.to_previous.empty()) return Status::error(path.string() + ": not a .flo file");
  if (field.to_previous.size() != cur.bgr.size())
    return Status::error(path.string() + ": " + std::to_string(field.to_previous.cols) + "x" +
                         std::to_string(field.to_previous.rows) + ", not the image's " + std::to_string(cur.bgr.cols) +
                         "x" + std::to_string(cur.bgr.rows));
  field.confidence = cv::Mat(field.to_previous.size(), CV_32F);
  for (int y = 0; y < field.to_previous.rows; ++y) {
    const auto* f = field.to_previous.ptr<cv::Vec2f>(y);
    float* c = field.confidence.ptr<float>(y);
    for (int x = 0; x < field.to_previous.cols; ++x) c[x] = std::isfinite(f[x][0]) ? 1.0f : 0.0f;
  }
  field.previous_seq = images[images.size() - 2].seq();
  frame.out("flow", std::move(field));
  return Status::ok();
}

}  // namespace graspflow::vision

GRASPFLOW_REGISTER_STAGE(graspflow::vision::TrueFlow)
