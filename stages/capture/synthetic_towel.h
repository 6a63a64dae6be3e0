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
// visible-against-background labels, the depth map).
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
  static Contract contract();
  Status open(const Params& params) override;
  Status process(FrameContext& frame) override;

  /// The scene the parameters describe (shared with `graspflow synth`'s checks and the tests).
  static Status scene_spec(const Params& params, sim::SceneSpec& spec);

 private:
  std::unique_ptr<sim::Scene> scene_;
  std::shared_ptr<const std::vector<sim::Pose>> poses_;  // shared with runs of the same scene
  StereoRig rig_;
  int produced_ = 0;
  SourcePacer pacer_;
};

/// The rectified rig of a simulated scene, as capture.stereo_dir would read it.
StereoRig rig_of(const sim::Scene& scene);
/// A rendered view's ground truth as the `truth` port carries it.
TowelTruth truth_of(const sim::View& view);

}  // namespace graspflow::vision
