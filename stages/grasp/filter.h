// grasp.filter: keeps the grasps the arm can carry out (design.md; source 000, section IV's
// grasping, which the paper did not check).
//
// Each candidate from grasp.corner is put in the arm's base frame (the camera's pose in that
// frame is a parameter: base_from_camera, ROS's body convention, REP 103) and checked, in this
// order, the first failure being its reason:
//   workspace  the grasp point and the pre-grasp point (approach_m back along the approach)
//              lie inside the arm's workspace box;
//   table      neither the gripper nor its approach corridor reaches below the table's top;
//   cloth      the gripper, swept along its approach, meets no cloth other than the patch it
//              grasps (the points within clearance_radius_m of the grasp point).
// The cloth is the stereo points on the foreground (when it is connected) whose match
// confidence reaches min_confidence: stereo's stray matches must not veto a grasp.
// The gripper is three boxes: two fingers `opening_m` apart and the palm behind them, each
// stretched back by approach_m to cover the approach. The cloth is the stereo point cloud
// around the grasp binned into voxel_m cubes (a cube with min_points points is occupied); the
// boxes are tested against each occupied cube with libccd's GJK.
//
// Output: every candidate, checked, feasible ones first by score; an infeasible one keeps its
// reason (rejected_because), which grasp_plan_t carries to lcm-spy.
#pragma once

#include "engine/stage.h"
#include "stages/camera_mount.h"
#include "stages/grasp/collision.h"
#include "stages/payload/corners.h"
#include "stages/payload/foreground.h"
#include "stages/payload/image.h"
#include "stages/payload/points.h"

namespace graspflow::vision {

struct GripperShape {
  double opening_m = 0.06;
  double finger_length_m = 0.05;
  double finger_width_m = 0.02;
  double finger_thickness_m = 0.01;
  double palm_depth_m = 0.03;
  double approach_m = 0.10;
  /// The fingers and the palm at a grasp, swept back along the approach; all in one frame.
  std::vector<Box> boxes(const cv::Vec3d& position, const cv::Vec3d& approach, const cv::Vec3d& closing) const;
  static void declare(SettingList<GripperShape>& s);
};

class GraspFilter : public Stage {
 public:
  struct Settings {
    CameraMount camera;
    double workspace_min_x_m = 0.1;
    double workspace_max_x_m = 1.0;
    double workspace_min_y_m = -0.6;
    double workspace_max_y_m = 0.6;
    double workspace_min_z_m = 0.3;
    double workspace_max_z_m = 1.6;
    double table_z_m = 0.0;
    GripperShape gripper;
    double clearance_radius_m = 0.05;
    double voxel_m = 0.01;
    int64_t min_points = 3;
    double min_confidence = 0.5;
    int64_t max_iterations = 100;
    std::string arm = "right";
    static void declare(SettingList<Settings>& s);
  };
  static Contract contract();
  Status open(const Params& params) override;
  Status process(FrameContext& frame) override;

  /// Ok when a grasp (camera frame, base-frame fields filled in) is feasible, else the reason
  /// it is not ("workspace: ...", "table: ...", "cloth: ..."). `cloud` may be null (no cloth check).
  Status check(const GraspCandidate& g, const PointCloud* cloud, const Foreground* fg, const StereoRig* rig) const;

 private:
  Settings settings_;
  Status check_cloth(const GraspCandidate& g, const PointCloud& cloud, const Foreground* fg,
                     const StereoRig* rig) const;

  CameraPose camera_;
  cv::Vec3d workspace_min_, workspace_max_;
};

}  // namespace graspflow::vision
