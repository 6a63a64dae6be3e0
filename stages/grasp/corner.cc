#include "stages/grasp/corner.h"

#include <algorithm>

#include "engine/registry.h"
#include "stages/paper_scale.h"
#include "stages/payload/foreground.h"

namespace graspflow::vision {

Contract CornerGrasp::contract() {
  Contract c("grasp.corner", "Grasp candidates 5 cm diagonally in from each accepted corner's tip");
  c.implements("source 000, sections III-D and IV (footnote 7: 5 cm)");
  c.input<Corners3D>("corners", "the 3-D corners");
  c.optional_input<Foreground>("foreground", "the foreground, to tell the towel's bottommost corner");
  c.output<GraspCandidates>("grasps", "ranked candidates; nothing when no corner is accepted");
  c.param_double("offset_m", 0.05, "m", "distance from the tip along the bisector").range(0, 1);
  c.param_string("mode", "first", "", "first: any corner; second: reject the bottommost").one_of({"first", "second"});
  c.param_double("bottom_margin_px", 150, "px at 3312x4416", "second mode: a tip this close to the lowest "
                 "foreground row is the bottommost corner").range(0, 10000);
  return c;
}

Status CornerGrasp::open(const Params& p) {
  offset_m_ = p.get_double("offset_m");
  second_ = p.get_string("mode") == "second";
  bottom_margin_px_ = p.get_double("bottom_margin_px");
  return Status::ok();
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
      const double margin = paper_pixels(bottom_margin_px_, fg->mask.size());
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
    g.position = c.tip + offset_m_ * bisector;
    g.approach = -c.normal;
    g.closing = cv::normalize(c.normal.cross(bisector));
    g.score = c.image.size;
    grasps.push_back(g);
  }
  std::sort(grasps.begin(), grasps.end(), [](const auto& a, const auto& b) { return a.score > b.score; });
  if (!grasps.empty()) frame.out("grasps", std::move(grasps));
  return Status::ok();
}

}  // namespace graspflow::vision

GRASPFLOW_REGISTER_STAGE(graspflow::vision::CornerGrasp)
