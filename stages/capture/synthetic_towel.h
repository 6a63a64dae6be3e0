// capture.synthetic_towel: a towel simulated as cloth (Bullet soft bodies, sim/cloth.h), held
// by a gripper and turned about the vertical axis through the grip in steps (source 000,
// section IV: 16 steps of 12 degrees, the towel left to settle after each), seen by a
// rectified stereo pair in front of a green background (sim/scene.h), with ground truth.
//
// The simulation runs when the stage opens: the drop, then every turn, keeping the cloth's
// pose at each view; process() renders one view per frame. So a run's throughput measures the
// perception stages, not the physics, and a view's pixels depend only on the parameters and
// the seed. The turns are one call each (sim::Scene::turn), so a source that turns the towel
// when an arm driver reports that it has turned can drive the same scene.
//
// Ports match capture.stereo_dir, plus `truth` (corners in 3-D and in both images, held and
// visible-against-background labels, the depth map, the towel's lowest point), and with
// `depth_camera: true` a Kinect-like depth image registered to the left camera (`depth`: the
// true depth through sim/depth_sensor.h's noise, holes and millimetres).
#pragma once

#include <memory>
#include <vector>

#include "engine/pacer.h"
#include "engine/stage.h"
#include "sim/scene.h"
#include "stages/payload/image.h"
#include "stages/payload/truth.h"

namespace graspflow::vision {

class SyntheticTowelSource : public Stage {
 public:
  struct Settings {
    int64_t views = 16;
    double step_deg = 12;
    int64_t width = 1632;
    int64_t height = 1224;
    double focal_px = 1400;
    double baseline_m = 0.1;
    double towel_width_m = 0.40;
    double towel_length_m = 0.60;
    double mass_kg = 0.25;
    double stretch = 0.9;
    double bending_length_m = 0.03;
    double hem = 0.8;
    std::string pattern = "stripes";
    std::string colour_a = "red";
    std::string colour_b = "pink";
    std::string grip = "corner";
    int64_t corner = 0;
    double grip_u_m = -1;
    double grip_v_m = -1;
    double distance_m = 1.1;
    double grip_y_m = -0.42;
    int64_t resolution = 30;
    double drop_s = 3;
    double turn_s = 0.4;
    double settle_s = 1.2;
    double thickness = 0.75;
    double noise = 3;
    bool gripper = true;
    int64_t seed = 1;
    double rate = 0;
    bool depth_camera = false;
    static void declare(SettingList<Settings>& s);
  };
  static Contract contract();
  Status open(const Params& params) override;
  Status process(FrameContext& frame) override;

  /// The scene the parameters describe (shared with `graspflow synth`'s checks and the tests).
  /// The simulated scene the settings describe, or why there is none (an unknown colour, a
  /// grip point off the towel).
  static Result<sim::SceneSpec> scene_spec(const Settings& settings);

 private:
  std::unique_ptr<sim::Scene> scene_;
  std::shared_ptr<const std::vector<sim::Pose>> poses_;  // shared with runs of the same scene
  StereoRig rig_;
  int produced_ = 0;
  bool depth_camera_ = false;
  uint64_t seed_ = 1;
  SourcePacer pacer_;
};

/// The rectified rig of a simulated scene, as capture.stereo_dir would read it.
StereoRig rig_of(const sim::Scene& scene);
/// A rendered view's ground truth as the `truth` port carries it; the pose gives the lowest point.
TowelTruth truth_of(const sim::View& view, const sim::Pose& pose);

}  // namespace graspflow::vision
