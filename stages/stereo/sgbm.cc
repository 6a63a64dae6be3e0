#include "stages/stereo/sgbm.h"

#include <algorithm>
#include <cmath>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/ximgproc/disparity_filter.hpp>

#include "engine/registry.h"
#include "stages/opencv_threads.h"
#include "stages/paper_scale.h"
#include "stages/payload/corners.h"

namespace graspflow::vision {

void consistent_disparity(const cv::Mat& left_bgr, const cv::Mat& right_bgr, const SgbmSettings& s,
                          cv::Mat& disparity, cv::Mat& confidence, int pad) {
  const int channels = left_bgr.channels();
  cv::Ptr<cv::StereoSGBM> left = cv::StereoSGBM::create(
      s.min_disparity, s.num_disparities, s.block_size, s.p1 * channels * s.block_size * s.block_size,
      s.p2 * channels * s.block_size * s.block_size, 0, 0, s.uniqueness, 0, 0, s.mode);
  cv::Ptr<cv::StereoMatcher> right = cv::ximgproc::createRightMatcher(left);
  // SGBM leaves the leftmost min + num - 1 columns unmatched (and the right matcher the
  // rightmost), since its full search range would leave the image there. Padding both images
  // by that much lets every pixel be searched over the disparities that stay inside the other
  // image; the left-right check below still rejects the ones that have no match.
  cv::Mat left_padded, right_padded;
  cv::copyMakeBorder(left_bgr, left_padded, 0, 0, pad, pad, cv::BORDER_REPLICATE);
  cv::copyMakeBorder(right_bgr, right_padded, 0, 0, pad, pad, cv::BORDER_REPLICATE);
  cv::Mat dl_padded, dr_padded;  // fixed point, 1/16 px; the right matcher's values are negated
  left->compute(left_padded, right_padded, dl_padded);
  right->compute(right_padded, left_padded, dr_padded);
  const cv::Rect image(pad, 0, left_bgr.cols, left_bgr.rows);
  const cv::Mat dl = dl_padded(image), dr = dr_padded(image);

  disparity = cv::Mat(dl.size(), CV_32F, cv::Scalar(std::nanf("")));
  confidence = cv::Mat(dl.size(), CV_32F, cv::Scalar(0));
  const int invalid = (s.min_disparity - 1) * 16;
  for (int y = 0; y < dl.rows; ++y) {
    const short* l = dl.ptr<short>(y);
    const short* r = dr.ptr<short>(y);
    float* d = disparity.ptr<float>(y);
    float* c = confidence.ptr<float>(y);
    for (int x = 0; x < dl.cols; ++x) {
      if (l[x] <= invalid) continue;
      const float dx = l[x] / 16.0f;
      const int xr = static_cast<int>(std::lround(x - dx));
      if (xr < 0 || xr >= dl.cols || r[xr] >= 0 || -r[xr] <= invalid) continue;  // no match inside the image
      const float diff = std::abs(dx - (-r[xr] / 16.0f));
      if (diff > s.lr_max_diff) continue;
      d[x] = dx;
      c[x] = std::exp(-diff);
    }
  }
}

Contract SgbmStereo::contract() {
  Contract c("stereo.sgbm", "Dense stereo by semi-global matching with a left-right check, then 3-D points");
  c.implements("source 000, section III-D and footnote 4");
  c.input<Image>("left", "the left rectified image");
  c.input<Image>("right", "the right rectified image");
  c.input<StereoRig>("rig", "the rectified geometry");
  c.gating_input<Corners2D>("corners", "the frame's corners: connected, the stage runs only when there is one, "
                              "and matches around their tips; unconnected, it matches the whole image");
  c.output<PointCloud>("points", "disparity, 3-D points in metres and their confidence");
  c.settings<Settings>();
  DebugImages::declare(c);
  return c;
}

void SgbmSettings::declare(SettingList<SgbmSettings>& s) {
  s.add(&SgbmSettings::num_disparities, "num_disparities", "px", "disparity search range (a multiple of 16)")
      .range(16, 1024);
  s.add(&SgbmSettings::min_disparity, "min_disparity", "px", "smallest disparity searched").range(-1024, 1024);
  s.add(&SgbmSettings::block_size, "block_size", "px", "matched block size (odd)").range(1, 31);
  s.add(&SgbmSettings::p1, "p1", "", "small-change penalty per channel and block pixel").range(0, 1000);
  s.add(&SgbmSettings::p2, "p2", "", "large-change penalty per channel and block pixel").range(0, 4000);
  s.add(&SgbmSettings::uniqueness, "uniqueness", "%", "margin the best match must win by").range(0, 100);
  s.add(&SgbmSettings::lr_max_diff, "lr_max_diff", "px", "largest left-right disagreement kept").range(0, 64);
  s.add_choice(&SgbmSettings::mode, "mode", "OpenCV's SGBM variant: 3way, sgbm (5 paths) or hh (8 paths)",
               {{"3way", int{cv::StereoSGBM::MODE_SGBM_3WAY}}, {"sgbm", int{cv::StereoSGBM::MODE_SGBM}},
                {"hh", int{cv::StereoSGBM::MODE_HH}}});
  s.rule([](const SgbmSettings& m) {
    if (m.num_disparities % 16 != 0) return Status::error("num_disparities must be a multiple of 16");
    if (m.block_size % 2 == 0) return Status::error("block_size must be odd");
    if (m.p2 <= m.p1) return Status::error("p2 must exceed p1");
    return Status::ok();
  });
}

void SgbmStereo::Settings::declare(SettingList<Settings>& s) {
  s.include(&Settings::matcher);
  s.add(&Settings::around_px, "around_px", "px at 3312x4416", "match only this close to a corner's tip; 0: everywhere")
      .range(0, 100000);
}

Status SgbmStereo::open(const Params& p) {
  settings_ = read_settings<Settings>(p);
  use_engine_threads_only();
  return debug_.open(p);
}

Status SgbmStereo::process(FrameContext& frame) {
  const Image& left = frame.in<Image>("left");
  const Image& right = frame.in<Image>("right");
  const StereoRig& rig = frame.in<StereoRig>("rig");
  if (left.bgr.size() != right.bgr.size()) return Status::error("left and right images differ in size");
  PointCloud cloud;
  cloud.disparity = cv::Mat(left.bgr.size(), CV_32F, cv::Scalar(std::nanf("")));
  cloud.confidence = cv::Mat(left.bgr.size(), CV_32F, cv::Scalar(0));
  const cv::Rect image(0, 0, left.bgr.cols, left.bgr.rows);
  std::vector<cv::Rect> regions;
  const Corners2D* corners = frame.in_optional<Corners2D>("corners");
  if (corners && settings_.around_px > 0) {
    // A square around each tip; the matcher also sees, to its left, every column a match in the
    // right image can come from.
    const int around = static_cast<int>(std::ceil(paper_pixels(settings_.around_px, left.bgr.size())));
    for (const Corner2D& c : *corners)
      regions.push_back(cv::Rect(static_cast<int>(c.tip.x) - around, static_cast<int>(c.tip.y) - around,
                                 2 * around + 1, 2 * around + 1) & image);
  } else {
    regions.push_back(image);
  }
  const int reach = std::max(0, settings_.matcher.min_disparity + settings_.matcher.num_disparities);
  for (const cv::Rect& r : regions) {
    if (r.area() == 0) continue;
    // The columns a match can come from, on both sides (the right matcher looks the other
    // way); padding only where the image ends before them.
    const cv::Rect wanted(r.x - reach, r.y, r.width + 2 * reach, r.height);
    const cv::Rect searched = wanted & image;
    const bool clipped = searched.width < wanted.width;
    cv::Mat d, c;
    consistent_disparity(left.bgr(searched), right.bgr(searched), settings_.matcher, d, c, clipped ? reach : 0);
    const cv::Rect inside(r.x - searched.x, 0, r.width, r.height);
    d(inside).copyTo(cloud.disparity(r));
    c(inside).copyTo(cloud.confidence(r));
  }
  cv::Mat zeroed = cloud.disparity.clone();
  cv::patchNaNs(zeroed, 0);
  cv::reprojectImageTo3D(zeroed, cloud.xyz, rig.Q, false, CV_32F);
  for (int y = 0; y < cloud.xyz.rows; ++y) {
    auto* p = cloud.xyz.ptr<cv::Vec3f>(y);
    const float* d = cloud.disparity.ptr<float>(y);
    for (int x = 0; x < cloud.xyz.cols; ++x)
      if (!std::isfinite(d[x]) || d[x] <= 0) p[x] = cv::Vec3f::all(std::nanf(""));
  }
  if (debug_.enabled()) {
    cv::Mat d16;
    zeroed.convertTo(d16, CV_16U, 16.0);  // disparity x 16, as the KITTI and Middlebury tools read it
    debug_.png("disparity16", frame.seq(), d16);
    debug_.png("disparity", frame.seq(),
               DebugImages::heat_map(zeroed, static_cast<float>(settings_.matcher.min_disparity + settings_.matcher.num_disparities)));
  }
  frame.out("points", std::move(cloud));
  return Status::ok();
}

}  // namespace graspflow::vision

GRASPFLOW_REGISTER_STAGE(graspflow::vision::SgbmStereo)
