#include "stages/flow/dis.h"

#include "engine/registry.h"

namespace graspflow::vision {

Contract DisFlow::contract() {
  Contract c("flow.dis", "Dense DIS optical flow to the previous frame and back, with round-trip confidence");
  c.implements("source 000, section IV and footnote 6");
  declare(c);
  c.settings<Settings>();
  return c;
}

void DisFlow::Settings::declare(SettingList<Settings>& s) {
  s.add(&Settings::preset, "preset", "", "OpenCV's DIS preset").one_of({"ultrafast", "fast", "medium"});
  s.add(&Settings::finest_scale, "finest_scale", "", "pyramid level refined down to, 0 the full resolution; -1: the preset's")
      .range(-1, 6);
  s.add(&Settings::refinement_iterations, "refinement_iterations", "", "variational refinement iterations at each level; -1: the preset's")
      .range(-1, 1000);
}

Status DisFlow::open(const Params& p) {
  settings_ = read_settings<Settings>(p);
  const std::string& preset = settings_.preset;
  preset_ = preset == "ultrafast" ? cv::DISOpticalFlow::PRESET_ULTRAFAST
            : preset == "medium"  ? cv::DISOpticalFlow::PRESET_MEDIUM
                                  : cv::DISOpticalFlow::PRESET_FAST;
  return TwoWayFlow::open(p);
}

cv::Mat DisFlow::flow(const cv::Mat& from, const cv::Mat& to) const {
  // One instance per call: DISOpticalFlow keeps per-call buffers, and this stage is parallel.
  cv::Ptr<cv::DISOpticalFlow> dis = cv::DISOpticalFlow::create(preset_);
  if (settings_.finest_scale >= 0) dis->setFinestScale(settings_.finest_scale);
  if (settings_.refinement_iterations >= 0) dis->setVariationalRefinementIterations(settings_.refinement_iterations);
  cv::Mat out;
  dis->calc(from, to, out);
  return out;
}

}  // namespace graspflow::vision

GRASPFLOW_REGISTER_STAGE(graspflow::vision::DisFlow)
