#include "stages/flow/farneback.h"

#include <opencv2/video/tracking.hpp>

#include "engine/registry.h"

namespace graspflow::vision {

Contract FarnebackFlow::contract() {
  Contract c("flow.farneback", "Dense Farneback optical flow to the previous frame and back, with round-trip confidence");
  c.implements("source 000, section IV and footnote 6 (an alternative flow method)");
  declare(c);
  c.param_double("pyr_scale", 0.5, "", "scale between pyramid levels").range(0.1, 0.9);
  c.param_int("levels", 5, "", "pyramid levels").range(1, 12);
  c.param_int("winsize", 15, "px", "averaging window").range(3, 101);
  c.param_int("iterations", 5, "", "iterations per level").range(1, 50);
  c.param_int("poly_n", 7, "px", "neighbourhood of the polynomial expansion").range(5, 7);
  c.param_double("poly_sigma", 1.5, "px", "Gaussian of the polynomial expansion").range(0.5, 3);
  return c;
}

Status FarnebackFlow::open(const Params& p) {
  pyr_scale_ = p.get_double("pyr_scale");
  levels_ = static_cast<int>(p.get_int("levels"));
  winsize_ = static_cast<int>(p.get_int("winsize"));
  iterations_ = static_cast<int>(p.get_int("iterations"));
  poly_n_ = static_cast<int>(p.get_int("poly_n"));
  poly_sigma_ = p.get_double("poly_sigma");
  return TwoWayFlow::open(p);
}

cv::Mat FarnebackFlow::flow(const cv::Mat& from, const cv::Mat& to) const {
  cv::Mat out;
  cv::calcOpticalFlowFarneback(from, to, out, pyr_scale_, levels_, winsize_, iterations_, poly_n_, poly_sigma_, 0);
  return out;
}

}  // namespace graspflow::vision

GRASPFLOW_REGISTER_STAGE(graspflow::vision::FarnebackFlow)
