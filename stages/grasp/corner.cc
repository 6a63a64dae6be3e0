#include "stages/grasp/corner.h"

#include <algorithm>

#include <opencv2/imgproc.hpp>

#include "engine/registry.h"
#include "stages/paper_scale.h"
#include "stages/payload/foreground.h"
#include "stages/payload/image.h"

namespace graspflow::vision {

Contract CornerGrasp::contract() {
  Contract c("grasp.corner", "Grasp candidates 5 cm diagonally in from each accepted corner's tip");
  c.implements("source 000, sections III-D and IV (footnote 7: 5 cm)");
  c.input<Corners3D>("corners", "the 3-D corners");
  c.optional_input<Foreground>("foreground", "the foreground, to tell the towel's bottommost corner");
  c.optional_input<Image>("image", "the left image, only to draw the grasps on for debug_dir");
  c.optional_input<StereoRig>("rig", "the rectified geometry, only to draw the grasps");
  c.output<GraspCandidates>("grasps", "ranked candidates; nothing when no corner is accepted");
  c.settings<Settings>();
  DebugImages::declare(c);
  return c;
}

void CornerGrasp::Settings::declare(SettingList<Settings>& s) {
  s.add(&Settings::offset_m, "offset_m", "m", "distance from the tip along the bisector").range(0, 1);
  s.add(&Settings::mode, "mode", "", "first: any corner; second: reject the bottommost").one_of({"first", "second"});
  s.add(&Settings::bottom_margin_px, "bottom_margin_px", "px at 3312x4416", "second mode: a tip this close to the lowest "
                 "foreground row is the bottommost corner").range(0, 10000);
}

Status CornerGrasp::open(const Params& p) {
  settings_ = read_settings<Settings>(p);
  second_ = settings_.mode == "second";
  return debug_.open(p);
}

Status CornerGrasp::process(FrameContext& frame) {
  const Corners3D& corners = frame.in<Corners3D>("corners");
  const Foreground* fg = frame.in_optional<Foreground>("foreground");
  std::vector<int> usable;
  for (int i = 0; i < static_cast<int>(corners.size()); ++i)
    if (corners[i].accepted) usable.push_back(i);
  if (second_ && !usable.empty()) {
    if (fg && fg->box.area() > 0) {
      const double lowest = fg->box.y + fg->box.height - 1;
      const double margin = paper_pixels(settings_.bottom_margin_px, fg->mask.size());
      usable.erase(std::remove_if(usable.begin(), usable.end(),
                                  [&](int i) { return corners[i].image.tip.y >= lowest - margin; }),
                   usable.end());
    } else {
      usable.erase(std::max_element(usable.begin(), usable.end(),
                                    [&](int i, int j) { return corners[i].image.tip.y < corners[j].image.tip.y; }));
    }
  }
  GraspCandidates grasps;
  for (int i : usable) {
    const Corner3D& c = corners[i];
    const cv::Vec3d bisector = cv::normalize(c.ray_a + c.ray_b);
    GraspCandidate g;
    g.corner = i;
    g.position = c.tip + settings_.offset_m * bisector;
    g.approach = -c.normal;
    g.closing = cv::normalize(c.normal.cross(bisector));
    g.score = c.image.size;
    grasps.push_back(g);
  }
  std::sort(grasps.begin(), grasps.end(), [](const auto& a, const auto& b) { return a.score > b.score; });
  const Image* image = frame.in_optional<Image>("image");
  const StereoRig* rig = frame.in_optional<StereoRig>("rig");
  if (debug_.enabled() && image && rig) {
    // Each grasp: where the fingers close (a cross), the closing axis (3 cm each way), its rank.
    cv::Mat picture = image->bgr.clone();
    for (size_t k = 0; k < grasps.size(); ++k) {
      const GraspCandidate& g = grasps[k];
      const cv::Point2f at = rig->project(g.position);
      cv::drawMarker(picture, at, cv::Scalar(255, 0, 255), cv::MARKER_CROSS, 48, 6);
      cv::line(picture, rig->project(g.position - 0.03 * g.closing), rig->project(g.position + 0.03 * g.closing),
               cv::Scalar(255, 255, 0), 6);
      cv::putText(picture, std::to_string(k + 1), at + cv::Point2f(14, -14), cv::FONT_HERSHEY_SIMPLEX, 2.0,
                  cv::Scalar(255, 0, 255), 2);
    }
    debug_.png("grasps", frame.seq(), picture);
  }
  if (!grasps.empty()) frame.out("grasps", std::move(grasps));
  return Status::ok();
}

}  // namespace graspflow::vision

GRASPFLOW_REGISTER_STAGE(graspflow::vision::CornerGrasp)
