// capture.flat_towel: a rigid, flat rectangular towel held by one corner, rendered by a
// rectified stereo pair in front of a green background while it turns about the vertical axis
// through the grip, with its ground truth.
//
// A stand-in for a recorded sequence: it needs no files and knows every answer, so a graph of
// the perception stages runs as shipped and its tests can check the corners in 2-D and 3-D. A
// flat towel has no folds; the simulated cloth of the scene issue replaces it for that.
//
// Geometry: the left camera at the origin looking down +z, y down, the right camera `baseline_m`
// along +x. The towel (width_m x height_m, one diagonal vertical under the grip) hangs with the
// grip at (0, grip_y_m, distance_m) and turns by start_deg + k * step_deg for view k. Its
// texture is stripes of two colours with sensor noise on top; the same seed gives the same
// pixels.
//
// Ports match capture.stereo_dir, plus `truth`.
#pragma once

#include <opencv2/core.hpp>

#include "engine/pacer.h"
#include "engine/stage.h"
#include "sim/noise.h"
#include "stages/payload/image.h"

namespace graspflow::vision {

class FlatTowelSource : public Stage {
 public:
  struct Settings {
    int64_t views = 16;
    double start_deg = -36;
    double step_deg = 4.8;
    int64_t width = 1632;
    int64_t height = 1224;
    double focal_px = 1600;
    double baseline_m = 0.1;
    double towel_width_m = 0.5;
    double towel_height_m = 0.35;
    double distance_m = 1.2;
    double grip_y_m = -0.3;
    double noise = 3;
    int64_t seed = 1;
    double rate = 0;
    static void declare(SettingList<Settings>& s);
  };
  static Contract contract();
  Status open(const Params& params) override;
  Status process(FrameContext& frame) override;

 private:
  Settings settings_;
  cv::Mat render(const cv::Vec3d corners[4], double eye_x, uint64_t noise_seed) const;

  StereoRig rig_;
  cv::Mat texture_;
  sim::SensorNoise sensor_noise_;
  int produced_ = 0;
  SourcePacer pacer_;
};

}  // namespace graspflow::vision
