#include "stages/flow/two_way.h"

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "stages/opencv_threads.h"
#include "stages/paper_scale.h"
#include "stages/payload/foreground.h"
#include "stages/payload/image.h"

namespace graspflow::vision {

void TwoWayFlow::declare(Contract& c) {
  c.input<Image>("image", "the camera image, as a window of 2 frames");
  c.optional_input<Foreground>("foreground", "the foreground, as a window of 2 frames: flow only inside its box");
  c.output<FlowField>("flow", "flow to the previous frame and its round-trip confidence");
  c.settings<Settings>();
  DebugImages::declare(c);
}

void TwoWayFlow::Settings::declare(SettingList<Settings>& s) {
  s.add(&Settings::max_megapixels, "max_megapixels", "Mpx", "rescale the box to at most this size before the flow")
      .range(0.01, 100);
  s.add(&Settings::margin_px, "margin_px", "px at 3312x4416", "widen the foreground's box by this much").range(0, 1000);
}

Status TwoWayFlow::open(const Params& p) {
  settings_ = read_settings<Settings>(p);
  use_engine_threads_only();
  return debug_.open(p);
}

FlowField TwoWayFlow::compute(const cv::Mat& current, const cv::Mat& previous, cv::Rect box) const {
  box &= cv::Rect(0, 0, current.cols, current.rows);
  FlowField out;
  out.to_previous = cv::Mat(current.size(), CV_32FC2, cv::Scalar::all(std::nanf("")));
  out.confidence = cv::Mat(current.size(), CV_32F, cv::Scalar(0));
  if (box.area() == 0) return out;

  const double scale = std::min(1.0, std::sqrt(settings_.max_megapixels * 1e6 / box.area()));
  cv::Mat cur, prev;  // continuous copies of the box: DIS insists on them
  if (scale < 1.0) {
    cv::resize(current(box), cur, cv::Size(), scale, scale, cv::INTER_AREA);
    cv::resize(previous(box), prev, cv::Size(), scale, scale, cv::INTER_AREA);
  } else {
    cur = current(box).clone();
    prev = previous(box).clone();
  }
  const cv::Mat forward = flow(cur, prev);   // current -> previous
  const cv::Mat backward = flow(prev, cur);  // previous -> current

  // Round trip: follow F, then B sampled where F lands (bilinear).
  cv::Mat map(forward.size(), CV_32FC2);
  for (int y = 0; y < forward.rows; ++y) {
    const auto* f = forward.ptr<cv::Vec2f>(y);
    auto* m = map.ptr<cv::Vec2f>(y);
    for (int x = 0; x < forward.cols; ++x) m[x] = cv::Vec2f(x + f[x][0], y + f[x][1]);
  }
  cv::Mat back_at;
  cv::remap(backward, back_at, map, cv::noArray(), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
            cv::Scalar::all(std::nanf("")));
  cv::Mat confidence(forward.size(), CV_32F);
  for (int y = 0; y < forward.rows; ++y) {
    const auto* f = forward.ptr<cv::Vec2f>(y);
    const auto* b = back_at.ptr<cv::Vec2f>(y);
    float* c = confidence.ptr<float>(y);
    for (int x = 0; x < forward.cols; ++x) {
      const float dx = f[x][0] + b[x][0], dy = f[x][1] + b[x][1];
      const float d = std::sqrt(dx * dx + dy * dy);
      c[x] = std::isfinite(d) ? std::exp(-0.2f * d) : 0.0f;  // footnote 6; 0 where B is undefined
    }
  }

  // Back to full resolution: the flow in full-resolution pixels.
  cv::Mat full_flow = forward, full_conf = confidence;
  if (scale < 1.0) {
    cv::resize(forward, full_flow, box.size(), 0, 0, cv::INTER_LINEAR);
    full_flow *= 1.0 / scale;
    cv::resize(confidence, full_conf, box.size(), 0, 0, cv::INTER_LINEAR);
  }
  full_flow.copyTo(out.to_previous(box));
  full_conf.copyTo(out.confidence(box));
  return out;
}

Status TwoWayFlow::process(FrameContext& frame) {
  const auto& images = frame.window("image");
  if (images.size() < 2) return Status::ok();  // the first frame: nothing to flow to
  const Image& cur = images.back().get<Image>();
  const Image& prev = images[images.size() - 2].get<Image>();
  if (cur.bgr.size() != prev.bgr.size()) return Status::error("the previous frame's image has another size");
  cv::Mat cur_grey, prev_grey;
  cv::cvtColor(cur.bgr, cur_grey, cv::COLOR_BGR2GRAY);
  cv::cvtColor(prev.bgr, prev_grey, cv::COLOR_BGR2GRAY);

  cv::Rect box(0, 0, cur_grey.cols, cur_grey.rows);
  const auto& masks = frame.window("foreground");
  if (!masks.empty() && !masks.back().empty()) {
    box = masks.back().get<Foreground>().box;
    if (masks.size() >= 2) box |= masks[masks.size() - 2].get<Foreground>().box;
    const int margin = static_cast<int>(std::lround(paper_pixels(settings_.margin_px, cur_grey.size())));
    box = cv::Rect(box.x - margin, box.y - margin, box.width + 2 * margin, box.height + 2 * margin);
  } else if (!masks.empty()) {
    return Status::ok();  // a foreground input that carries nothing: no object, no flow
  }
  FlowField field = compute(cur_grey, prev_grey, box);
  field.previous_seq = images[images.size() - 2].seq();
  if (debug_.enabled()) {
    debug_.png("flow", frame.seq(), DebugImages::flow_colour(field.to_previous));
    debug_.png("confidence", frame.seq(), DebugImages::heat_map(field.confidence, 1.0f));
    debug_.flo("flow", frame.seq(), field.to_previous);
  }
  frame.out("flow", std::move(field));
  return Status::ok();
}

}  // namespace graspflow::vision
