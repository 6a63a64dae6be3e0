#include "stages/flow/farneback.h"

#include <opencv2/video/tracking.hpp>

#include "engine/registry.h"

namespace graspflow::vision {

Contract FarnebackFlow::contract() {
  Contract c("flow.farneback", "Dense Farneback optical flow to the previous frame and back, with round-trip confidence");
  c.implements("source 000, section IV and footnote 6 (an alternative flow method)");
  declare(c);
  c.settings<Settings>();
  return c;
}

void FarnebackFlow::Settings::declare(SettingList<Settings>& s) {
  s.add(&Settings::pyr_scale, "pyr_scale", "", "scale between pyramid levels").range(0.1, 0.9);
  s.add(&Settings::levels, "levels", "", "pyramid levels").range(1, 12);
  s.add(&Settings::winsize, "winsize", "px", "averaging window").range(3, 101);
  s.add(&Settings::iterations, "iterations", "", "iterations per level").range(1, 50);
  s.add(&Settings::poly_n, "poly_n", "px", "neighbourhood of the polynomial expansion").range(5, 7);
  s.add(&Settings::poly_sigma, "poly_sigma", "px", "Gaussian of the polynomial expansion").range(0.5, 3);
}

Status FarnebackFlow::open(const Params& p) {
  settings_ = read_settings<Settings>(p);
  return TwoWayFlow::open(p);
}

cv::Mat FarnebackFlow::flow(const cv::Mat& from, const cv::Mat& to) const {
  cv::Mat out;
  cv::calcOpticalFlowFarneback(from, to, out, settings_.pyr_scale, settings_.levels, settings_.winsize, settings_.iterations, settings_.poly_n, settings_.poly_sigma, 0);
  return out;
}

}  // namespace graspflow::vision

GRASPFLOW_REGISTER_STAGE(graspflow::vision::FarnebackFlow)
