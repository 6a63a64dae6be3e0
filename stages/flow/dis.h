// flow.dis: OpenCV's DIS optical flow (Kroeger et al., ECCV 2016) in both directions, with the
// round-trip confidence of source 000, footnote 6. Ports and shared parameters: two_way.h.
//
// Parameters beyond two_way.h:
//   preset        string, ultrafast | fast | medium: OpenCV's DISOpticalFlow presets (default fast)
//   finest_scale  int, the pyramid level the flow is refined down to (0: full resolution);
//                 -1 keeps the preset's (fast and medium stop at 2 and 1 levels above)
//   refinement_iterations  int, the variational refinement's iterations at each level (0: none);
//                 -1 keeps the preset's (5 for fast and medium, 0 for ultrafast)
#pragma once

#include <opencv2/video/tracking.hpp>

#include "stages/flow/two_way.h"

namespace graspflow::vision {

class DisFlow : public TwoWayFlow {
 public:
  struct Settings {
    std::string preset = "fast";
    int64_t finest_scale = -1;
    int64_t refinement_iterations = -1;
    static void declare(SettingList<Settings>& s);
  };
  static Contract contract();
  Status open(const Params& params) override;

 protected:
  cv::Mat flow(const cv::Mat& from, const cv::Mat& to) const override;

 private:
  Settings settings_;
  int preset_ = cv::DISOpticalFlow::PRESET_FAST;
};

}  // namespace graspflow::vision
