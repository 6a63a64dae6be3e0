// stereo.sgbm: dense disparity on the rectified pair by semi-global matching (Hirschmüller,
// PAMI 2008, as OpenCV's StereoSGBM), kept only where the left and right disparities agree,
// then 3-D points (source 000, section III-D and footnote 4).
//
// With `corners` connected it runs only for frames with at least one corner (footnote 4): the
// input carries nothing on frames without one, so the engine skips this stage there. Without
// it, the stage is plain stereo over the whole image.
//
// A left disparity d at x is kept when the right view's disparity at x - d is within
// `lr_max_diff` of it; its confidence is exp(-|difference|). Points come from the rig's Q.
// Only the square within `around_px` of each corner's tip is matched (0, or no `corners` input:
// the whole image): the plane fit needs no more, and matching is by far the costliest step of
// the graph. Outside it the disparity is NaN.
//
// Parameters:
//   num_disparities int px (256), min_disparity int px (0), block_size int px (5),
//   p1 / p2 per channel and pixel of the block, the smoothness penalties (8, 32; OpenCV's
//   P1 = p1 * channels * block^2), uniqueness % (10), lr_max_diff px (1),
//   around_px px at 3312x4416 (400), mode 3way | sgbm | hh (3way: OpenCV's MODE_SGBM_3WAY, the
//   fastest, and on Aloe the most accurate of the three)
#pragma once

#include <opencv2/core.hpp>

#include "engine/stage.h"
#include "stages/debug_images.h"
#include "stages/payload/image.h"
#include "stages/payload/points.h"

namespace graspflow::vision {

struct SgbmSettings {
  int num_disparities = 256;
  int min_disparity = 0;
  int block_size = 5;
  int p1 = 8, p2 = 32;
  int uniqueness = 10;
  double lr_max_diff = 1;
  int mode = 2;  ///< cv::StereoSGBM::MODE_SGBM_3WAY; MODE_SGBM = 0, MODE_HH = 1
  static void declare(SettingList<SgbmSettings>& s);
};

/// Left-view disparity (CV_32F, NaN where unmatched or inconsistent) and its confidence.
/// `pad` columns are replicated on both sides first, so that pixels near the borders are
/// searched too (min_disparity + num_disparities covers every disparity).
void consistent_disparity(const cv::Mat& left_bgr, const cv::Mat& right_bgr, const SgbmSettings& s,
                          cv::Mat& disparity, cv::Mat& confidence, int pad);

class SgbmStereo : public Stage {
 public:
  struct Settings {
    SgbmSettings matcher;
    double around_px = 400;
    static void declare(SettingList<Settings>& s);
  };
  static Contract contract();
  Status open(const Params& params) override;
  Status process(FrameContext& frame) override;
  std::string report() const override { return debug_.report(); }

 private:
  Settings settings_;
  DebugImages debug_;
};

}  // namespace graspflow::vision
