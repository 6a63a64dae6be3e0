#include "stages/border/score.h"

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "engine/registry.h"
#include "stages/opencv_threads.h"
#include "stages/paper_scale.h"

namespace graspflow::vision {

Contract BorderScore::contract() {
  Contract c("border.score", "Border classification: the score S_t of Eq. 1 and the border points B_t");
  c.implements("source 000, section III-B, Eq. 1, footnotes 3 and 7");
  c.input<Foreground>("foreground", "mask and boundary points E_t of this frame");
  c.optional_input<FlowField>("flow", "flow to the previous frame; without it S starts again from 0");
  c.output<BorderMap>("border", "the score S_t and the border points B_t");
  c.settings<Settings>();
  c.serial();
  DebugImages::declare(c);
  return c;
}

void BorderScore::Settings::declare(SettingList<Settings>& s) {
  s.add(&Settings::delta_px, "delta_px", "px at 3312x4416", "inward dilation of E_t and the averaging disk's radius")
      .range(1, 1000);
  s.add(&Settings::threshold, "threshold", "", "average score a steep edge needs to be a border").range(0, 1000);
  s.add(&Settings::threshold_horizontal, "threshold_horizontal", "", "the same for edges near horizontal").range(0, 1000);
  s.add(&Settings::steep_deg, "steep_deg", "deg", "edges more than this from horizontal are steep").range(0, 90);
}

Status BorderScore::open(const Params& p) {
  settings_ = read_settings<Settings>(p);
  use_engine_threads_only();
  return debug_.open(p);
}

BorderMap BorderScore::step(const Foreground& fg, const FlowField* flow, uint64_t seq) {
  const cv::Size size = fg.mask.size();
  const double delta = paper_pixels(settings_.delta_px, size);

  // E'_t: foreground pixels within delta of the background.
  cv::Mat distance;
  cv::distanceTransform(fg.mask, distance, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  const cv::Mat band = (fg.mask > 0) & (distance <= delta);

  BorderMap out;
  out.score = cv::Mat(size, CV_32F, cv::Scalar(0));
  const bool continues = flow && previous_seq_ && flow->previous_seq == *previous_seq_ &&
                         previous_score_.size() == size && flow->to_previous.size() == size;
  if (continues) {
    cv::Mat map(size, CV_32FC2);
    for (int y = 0; y < size.height; ++y) {
      const auto* f = flow->to_previous.ptr<cv::Vec2f>(y);
      auto* m = map.ptr<cv::Vec2f>(y);
      for (int x = 0; x < size.width; ++x) m[x] = cv::Vec2f(x + f[x][0], y + f[x][1]);
    }
    cv::Mat carried;  // S_{t-1}(u + F_t(u)), bilinear (footnote 3); 0 off the image or where F is NaN
    cv::remap(previous_score_, carried, map, cv::noArray(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, 0);
    cv::patchNaNs(carried, 0);
    cv::Mat s = flow->confidence.mul(carried) + 1.0;
    s.copyTo(out.score, band);
  }
  // Without a previous score, S_t = 0 (Eq. 1's first frame).

  // B_t: edge points whose foreground-only disk average of S exceeds their threshold.
  const int r = static_cast<int>(std::ceil(delta));
  const float r2 = static_cast<float>(delta * delta);
  const double steep = std::sin(settings_.steep_deg * CV_PI / 180.0);
  out.edge_score.reserve(fg.edges.size());
  out.edge_border.assign(fg.edges.size(), 0);
  for (size_t k = 0; k < fg.edges.size(); ++k) {
    const EdgePoint& e = fg.edges[k];
    const int cx = static_cast<int>(std::lround(e.position.x)), cy = static_cast<int>(std::lround(e.position.y));
    double sum = 0;
    int count = 0;
    for (int y = std::max(0, cy - r); y <= std::min(size.height - 1, cy + r); ++y) {
      const uchar* m = fg.mask.ptr<uchar>(y);
      const float* s = out.score.ptr<float>(y);
      for (int x = std::max(0, cx - r); x <= std::min(size.width - 1, cx + r); ++x) {
        const float dx = static_cast<float>(x - cx), dy = static_cast<float>(y - cy);
        if (dx * dx + dy * dy > r2 || !m[x]) continue;
        sum += s[x];
        ++count;
      }
    }
    out.edge_score.push_back(count ? static_cast<float>(sum / count) : std::nanf(""));
    if (count == 0) continue;
    // |sin| of the edge's angle to the horizontal: above sin(steep_deg) the edge is steep.
    const bool is_steep = std::abs(e.direction.y) > steep;
    if (sum / count > (is_steep ? settings_.threshold : settings_.threshold_horizontal)) {
      out.points.push_back(e);
      out.edge_border[k] = 1;
    }
  }
  previous_score_ = out.score;
  previous_seq_ = seq;
  return out;
}

Status BorderScore::process(FrameContext& frame) {
  const Foreground& fg = frame.in<Foreground>("foreground");
  BorderMap border = step(fg, frame.in_optional<FlowField>("flow"), frame.seq());
  if (debug_.enabled()) {
    cv::Mat picture = DebugImages::heat_map(border.score, 8.0f);
    for (const EdgePoint& e : border.points) cv::circle(picture, e.position, 1, cv::Scalar(255, 255, 0), -1);
    debug_.png("border", frame.seq(), picture);
  }
  frame.out("border", std::move(border));
  return Status::ok();
}

}  // namespace graspflow::vision

GRASPFLOW_REGISTER_STAGE(graspflow::vision::BorderScore)
