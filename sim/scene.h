// A simulated hanging-towel scene with its ground truth: the cloth simulation (sim/cloth.h)
// seen by a rectified stereo pair in front of a solid green background (sim/render.h), with
// the gripper that holds it, optical blur and sensor noise.
//
// Ground truth for each view, per towel corner: its 3-D position, where it appears in both
// images, whether the gripper holds it, and whether it is visible against the background. The
// last is source 000's label for a positive (section V: "only corners of the towel visible
// against the background in the image were labeled positive"): the corner is not hidden
// behind anything, and background shows around its tip (at least `against_fraction` of the
// pixels within `against_radius_px` of it), so a corner that lies in front of the cloth or
// behind it is not one.
#pragma once

#include <array>
#include <cstdint>
#include <memory>

#include <opencv2/core.hpp>

#include "sim/cloth.h"
#include "sim/noise.h"
#include "sim/render.h"
#include "sim/towel.h"

namespace graspflow::sim {

struct RigSpec {
  cv::Size size{1632, 1224};
  double focal_px = 1400;  ///< at that size
  double baseline_m = 0.1;
};

struct SceneSpec {
  TowelSpec towel;
  GripSpec grip;
  SimSettings sim;
  RigSpec rig;
  double noise = 3;         ///< grey levels, standard deviation
  double blur_px = 0.7;     ///< optics, Gaussian sigma
  bool gripper = true;      ///< draw the fingers and wrist that hold the towel
  bool truth_maps = false;  ///< also compute ViewTruth::cloth_uv and hem_m (graspflow synth writes them)
  uint64_t seed = 1;
};

struct CornerTruth {
  cv::Vec3d position;                 ///< left camera frame, metres
  cv::Point2d left, right;            ///< in the rectified images, px
  bool held = false;                  ///< in the gripper's fingers
  bool in_image = false;              ///< inside the left image
  bool against_background = false;    ///< the positive label: visible against the background
};

struct ViewTruth {
  double rotation_deg = 0;
  std::array<CornerTruth, 4> corners;
  cv::Mat depth;  ///< CV_32F, the left image's depth, metres; 0 on the background
  /// CV_32F: for each pixel of the left image that shows the towel, how far the cloth point
  /// seen there lies from the towel's nearest hem, metres (along the cloth); -1 elsewhere. An
  /// outline pixel near 0 is a real border, one far from it a fold: the truth that border
  /// classification (source 000, section III-B) is scored against. Empty unless
  /// SceneSpec::truth_maps.
  cv::Mat hem_m;
  /// CV_32FC2: the towel coordinates (metres, u across, v down the towel as laid flat) of the
  /// cloth point each left pixel shows; NaN off the towel. Empty unless SceneSpec::truth_maps.
  cv::Mat cloth_uv;
};

struct View {
  cv::Mat left, right;  ///< CV_8UC3, rectified
  ViewTruth truth;
  /// Where the gripper holds the cloth in the left image: not ground truth but what the robot
  /// knows from its own kinematics, so a detector may use it.
  std::vector<cv::Point2d> grips_left;
};

/// The labelling rule, on its own so it can be tested on hand-built scenes: whether `corner`
/// (left camera frame) is visible in `seen` against the background.
struct AgainstBackground {
  double radius_px = 8;     ///< at 1632x1224; scaled with the image diagonal
  double fraction = 0.25;   ///< of the disc that must be background
  double occlusion_m = 0.015;  ///< a surface this much nearer than the corner hides it
};
bool against_background(const Rendering& seen, const Camera& camera, const cv::Vec3d& corner,
                        const AgainstBackground& rule = {});

/// The towel's state at a view: what render_view draws.
struct Pose {
  ClothMesh mesh;
  double rotation_deg = 0;
};

class Scene {
 public:
  explicit Scene(const SceneSpec& spec);

  /// Drops the towel under the grip and lets it settle (the first view's state).
  void settle();
  /// Turns the grip about the vertical axis, then lets the towel settle.
  void turn(double degrees);
  /// The towel as it is now.
  Pose pose() const;
  /// Renders a pose; `index` picks the sensor noise, so each view has its own. Thread-safe.
  View render_view(const Pose& pose, int index) const;
  /// The true optical flow from the left image of `current` to that of `previous`, as
  /// flow.dis estimates it (CV_32FC2, px): where the cloth point each pixel shows was seen in
  /// the previous view. NaN where no towel is seen, and where the point was not seen then
  /// (hidden behind cloth or the gripper, or outside the image). Both truths need truth_maps.
  cv::Mat flow_truth(const Pose& current, const ViewTruth& current_truth, const Pose& previous,
                     const ViewTruth& previous_truth) const;
  /// The points the gripper holds, left camera frame: the grip, or the two held corners.
  std::vector<cv::Vec3d> grip_points(const Pose& pose) const;

  const Camera& left_camera() const { return left_; }
  const Camera& right_camera() const { return right_; }
  const ClothSim& cloth() const { return cloth_; }
  const SceneSpec& spec() const { return spec_; }

 private:
  std::vector<Surface> surfaces(const Pose& pose, std::vector<cv::Vec3d>& gripper_positions,
                                std::vector<cv::Vec3i>& gripper_triangles) const;
  cv::Mat finish(const cv::Mat& rendered, uint64_t noise_seed) const;

  SceneSpec spec_;
  ClothSim cloth_;
  Camera left_, right_;
  cv::Mat texture_;
  double texels_per_m_ = 800;
  SensorNoise noise_;
};

/// The towel's texture: its pattern in its two colours with a fine weave on top, so that flow
/// and stereo have something to match on a plain towel too.
cv::Mat towel_texture(const TowelSpec& towel, double texels_per_m, uint64_t seed);

}  // namespace graspflow::sim
