#include "stages/flow/deep.h"

#include <opencv2/optflow.hpp>

#include "engine/registry.h"

namespace graspflow::vision {

Contract DeepFlow::contract() {
  Contract c("flow.deepflow", "Dense DeepFlow (variational) optical flow to the previous frame and back, with round-trip confidence");
  c.implements("source 000, section IV and footnote 6 (a variational flow, as the paper's [20])");
  declare(c);
  return c;
}

cv::Mat DeepFlow::flow(const cv::Mat& from, const cv::Mat& to) const {
  // One instance per call: the algorithm keeps buffers per call, and this stage is parallel.
  cv::Ptr<cv::DenseOpticalFlow> deep = cv::optflow::createOptFlow_DeepFlow();
  cv::Mat out;
  deep->calc(from, to, out);
  return out;
}

}  // namespace graspflow::vision

GRASPFLOW_REGISTER_STAGE(graspflow::vision::DeepFlow)
