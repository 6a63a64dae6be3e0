// segment.background: the cloth a robot holds, against a real room's background, by colour
// alone: no green screen.
//
// The camera is fixed; the room behind the cloth is learned from frames in which the robot
// holds nothing in view (FrameInfo.grips empty): the per-pixel median of `learn_frames` of
// them, one every `learn_every`, so an arm passing through some of them does not stay in the
// model. Or the background is a photograph of the empty scene (`background`). On a frame with
// a grip, the foreground is what differs from the background, in CIE Lab (|dL| + 2|da| + 2|db|
// above `threshold`, chroma weighted as it is the cue shadows do not fake), inside the image of
// a cone hanging from the grip (`cone_deg` half angle, `grip_radius_px` wide at the grip: what
// hangs from a gripper lies below it, source 003 section 3.3.1 does the same in depth), cleaned
// by an opening and a closing, reduced to the largest part and its holes filled.
//
// Limits, honestly: a cloth of the background's colour where it hangs is not seen; a shadow the
// cloth throws on a wall near it is taken as cloth where it darkens the wall enough; another
// arm inside the cone is taken as cloth; the camera must not move after the background was
// learned. Per frame the output says the mask's share of the image and a confidence: the share
// of the mask's pixels whose difference is well clear of the threshold (twice it).
//
// Parameters:
//   background      string, an image of the empty scene; empty: learn it from frames without a grip
//   learn_frames    int, frames the learned background is the median of (default 17)
//   learn_every     int, take one frame without a grip in this many (default 10)
//   threshold       double, the Lab difference that makes a pixel foreground (default 25)
//   cone_deg        double, the half angle of the cone below the grip (default 20)
//   grip_radius_px  double, the cone's half width at the grip (default 40)
//   region_px       int, the segmented region reaches this far below the grip (default 600)
//   scale           double, segment at this scale of the image (default 0.5)
//   debug_dir       string, pictures of the difference and the mask
#pragma once

#include <vector>

#include "engine/stage.h"
#include "stages/debug_images.h"
#include "stages/payload/foreground.h"
#include "stages/payload/image.h"
#include "stages/segment/plausibility.h"

namespace graspflow::vision {

class BackgroundSegment : public Stage {
 public:
  struct Settings {
    std::string background;
    int64_t learn_frames = 17;
    int64_t learn_every = 10;
    double threshold = 25;
    double cone_deg = 20;
    double grip_radius_px = 40;
    int64_t region_px = 600;
    double scale = 0.5;
    static void declare(SettingList<Settings>& s);
  };
  static Contract contract();
  Status open(const Params& params) override;
  Status process(FrameContext& frame) override;
  std::string report() const override;

  /// The mask of what hangs from `grip` in `image`, against `background` (both the same size,
  /// BGR); `confidence` receives the share of clear pixels. Exposed for tests and benchmarks.
  static cv::Mat segment(const cv::Mat& image, const cv::Mat& background, cv::Point2f grip, const Settings& s,
                         double* confidence = nullptr);

 private:
  Status learn(const Image& image);

  Settings settings_;
  cv::Mat background_;                // BGR, the image's size; empty until learned
  std::vector<cv::Mat> samples_;      // frames without a grip, while learning
  uint64_t frames_without_grip_ = 0;
  uint64_t segmented_ = 0;
  MaskPlausibility plausibility_{"segment.background"};
  DebugImages debug_;
};

}  // namespace graspflow::vision
