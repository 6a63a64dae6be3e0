// segment.chroma_key: the foreground against a known solid background colour, and its boundary
// points E_t with sub-pixel position and direction (source 000, section III-B and section IV:
// "a known solid-color background was used to simplify foreground-background segmentation").
//
// A pixel is background when its HSV colour lies in [hue_min, hue_max] x [sat_min, 255] x
// [val_min, 255] (OpenCV's hue runs 0..180; green is about 35..85). The mask is opened and
// closed by `morph_px`, and only the `components` largest connected parts are kept. Boundary
// points come from the mask's contours (outer and holes), smoothed along the contour with a
// Gaussian of `smooth_px`, which gives their sub-pixel position and tangent.
//
// With `mask_dir` set, the mask is read from the file of the same name as the image in that
// folder instead (for data that comes with masks); its boundary is found the same way.
//
// A mask over half the image, or none, is implausible for a held cloth (the background is not
// the colour keyed: a real lab's shelves), and the stage warns once (plausibility.h).
//
// Lengths in px are at 3312x4416 and scale with the image (stages/paper_scale.h).
#pragma once

#include "engine/stage.h"
#include "stages/debug_images.h"
#include "stages/payload/foreground.h"
#include "stages/segment/plausibility.h"

namespace graspflow::vision {

class ChromaKeySegment : public Stage {
 public:
  struct Settings {
    int64_t hue_min = 35;
    int64_t hue_max = 85;
    int64_t sat_min = 60;
    int64_t val_min = 40;
    double morph_px = 12;
    int64_t components = 1;
    double smooth_px = 8;
    std::string mask_dir;
    static void declare(SettingList<Settings>& s);
  };
  static Contract contract();
  Status open(const Params& params) override;
  Status process(FrameContext& frame) override;
  std::string report() const override { return debug_.report(); }

  /// The pixels not of the background's colour (255), opened and closed by `morph_px`: the
  /// mask before its largest parts are kept.
  static cv::Mat key(const cv::Mat& bgr, const Settings& s);
  /// Fills in a mask's box and its boundary points E_t, smoothed by `smooth_px` (at
  /// 3312x4416, scaled with the image): what every segmentation stage's foreground carries.
  static void outline(Foreground& fg, double smooth_px);
  /// The boundary points of a mask, smoothed by `sigma_px` along each contour.
  static std::vector<EdgePoint> boundary(const cv::Mat& mask, double sigma_px, int min_contour_points);

 private:
  Settings settings_;
  MaskPlausibility plausibility_{"segment.chroma_key"};
  DebugImages debug_;
};

}  // namespace graspflow::vision
