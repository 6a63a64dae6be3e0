// grasp.corner: grasp candidates at the accepted 3-D corners (source 000, sections III-D and IV).
//
// The grasp point lies offset_m (5 cm in the paper) diagonally in from the tip, along the
// bisector of the corner's rays in its plane. The gripper approaches against the plane's
// normal (towards the cloth from the camera's side) and its fingers close across the bisector,
// in the plane. In `first` mode every accepted corner gives a candidate. In `second` mode (the
// towel already held by one corner) the bottommost corner is rejected, so that the towel ends
// up held by two adjacent corners (section IV): the corner whose tip is lowest in the image,
// or, with the optional foreground, any corner whose tip lies within bottom_margin_px of the
// foreground's lowest row. Candidates are ranked by the corner's size in the image.
//
// Collision and reachability filtering come after this stage (its `grasps` output is the seam).
#pragma once

#include "engine/stage.h"
#include "stages/debug_images.h"
#include "stages/payload/corners.h"

namespace graspflow::vision {

class CornerGrasp : public Stage {
 public:
  struct Settings {
    double offset_m = 0.05;
    std::string mode = "first";
    double bottom_margin_px = 150;
    static void declare(SettingList<Settings>& s);
  };
  static Contract contract();
  Status open(const Params& params) override;
  Status process(FrameContext& frame) override;
  std::string report() const override { return debug_.report(); }

 private:
  Settings settings_;
  bool second_ = false;
  DebugImages debug_;
};

}  // namespace graspflow::vision
