#include "stages/flow/dis.h"

#include "engine/registry.h"

namespace graspflow::vision {

Contract DisFlow::contract() {
  Contract c("flow.dis", "Dense DIS optical flow to the previous frame and back, with round-trip confidence");
  c.implements("source 000, section IV and footnote 6");
  declare(c);
  c.param_string("preset", "fast", "", "OpenCV's DIS preset").one_of({"ultrafast", "fast", "medium"});
  c.param_int("finest_scale", -1, "", "pyramid level refined down to, 0 the full resolution; -1: the preset's")
      .range(-1, 6);
  c.param_int("refinement_iterations", -1, "", "variational refinement iterations at each level; -1: the preset's")
      .range(-1, 1000);
  return c;
}

Status DisFlow::open(const Params& p) {
  const std::string& preset = p.get_string("preset");
  preset_ = preset == "ultrafast" ? cv::DISOpticalFlow::PRESET_ULTRAFAST
            : preset == "medium"  ? cv::DISOpticalFlow::PRESET_MEDIUM
                                  : cv::DISOpticalFlow::PRESET_FAST;
  finest_scale_ = static_cast<int>(p.get_int("finest_scale"));
  refinement_iterations_ = static_cast<int>(p.get_int("refinement_iterations"));
  return TwoWayFlow::open(p);
}

cv::Mat DisFlow::flow(const cv::Mat& from, const cv::Mat& to) const {
  // One instance per call: DISOpticalFlow keeps per-call buffers, and this stage is parallel.
  cv::Ptr<cv::DISOpticalFlow> dis = cv::DISOpticalFlow::create(preset_);
  if (finest_scale_ >= 0) dis->setFinestScale(finest_scale_);
  if (refinement_iterations_ >= 0) dis->setVariationalRefinementIterations(refinement_iterations_);
  cv::Mat out;
  dis->calc(from, to, out);
  return out;
}

}  // namespace graspflow::vision

GRASPFLOW_REGISTER_STAGE(graspflow::vision::DisFlow)
