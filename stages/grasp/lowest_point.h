// grasp.lowest_point: a grasp at the lowest point of a garment hanging from one gripper
// (source 003, section 3.3.1: "the lowest point is detected on the Z axis of the robot's frame
// ... constrained within a cone ... the lowest point is mean shifted and then planar fitting is
// applied. The plane with the minimum mean square error is selected. The normal that
// corresponds to that plane is perpendicular to the gripper's grasping orientation. If this pose
// is out of the robot's workspace, the holding arm rotates the garment").
//
// On the points of the cloth's mask (segment.depth_cone's, so the cone is applied there):
//   1. the lowest point L along `down` (the robot's vertical in the camera's frame) that has at
//      least 10 points within 1 cm across the view (a lone speck below the cloth is not its lowest point);
//   2. one mean-shift step: G, the mean of the points within `shift_radius_m` of L, which moves
//      the grasp from one noisy pixel onto the cloth around it; G keeps that mean across, and is
//      put `grasp_above_m` above L down the vertical (where the cloth is seen edge-on the mean
//      lies well above the hem, and the fingers are to take the hem);
//   3. planes fitted (least squares, by PCA) to the points within each of `plane_radii_m` of G;
//      the one of least mean squared residual gives the normal n;
//   4. the grasp: at G, the fingers closing along n (across the cloth), approaching
//      perpendicular to n and to `down` (sideways, in the cloth's plane), from the camera's left
//      or right (`from`).
// With `workspace_m` set ("x0,x1,y0,y1,z0,z1", the camera's frame), a grasp outside it is still
// output, with `rejected_because` saying which bound it passes: a procedure then turns the
// garment, as source 003's does (grasp.filter still checks it against an arm's reach).
//
// Parameters:
//   down            string, the robot's vertical in the camera's frame (default "0,1,0")
//   shift_radius_m  double, the mean-shift radius (default 0.03)
//   grasp_above_m   double, the grasp's height above the lowest point (default 0.01)
//   plane_radii_m   string, the neighbourhoods planes are fitted to, comma-separated (default "0.02,0.03,0.04,0.05")
//   from            string, "left" or "right": the side the grasping gripper comes from (default left)
//   workspace_m     string, "x0,x1,y0,y1,z0,z1" in the camera's frame; empty: no check (default "")
#pragma once

#include <vector>

#include "engine/stage.h"
#include "stages/debug_images.h"
#include "stages/payload/corners.h"
#include "stages/payload/depth.h"
#include "stages/payload/foreground.h"

namespace graspflow::vision {

class LowestPointGrasp : public Stage {
 public:
  struct Settings {
    std::string down = "0,1,0";
    double shift_radius_m = 0.03;
    double grasp_above_m = 0.01;
    std::string plane_radii_m = "0.02,0.03,0.04,0.05";
    std::string from = "left";
    std::string workspace_m;
    static void declare(SettingList<Settings>& s);
  };
  static Contract contract();
  Status open(const Params& params) override;
  Status process(FrameContext& frame) override;
  std::string report() const override { return debug_.report(); }

  /// What the method finds on a set of cloth points: the grasp, and the lowest point itself.
  struct Found {
    cv::Vec3f lowest;
    GraspCandidate grasp;
    double plane_mse_m2 = 0;
    double plane_radius_m = 0;
  };
  /// Empty when there are too few points for a plane. Exposed for tests.
  static std::optional<Found> find(const std::vector<cv::Vec3f>& cloth, cv::Vec3f down, double shift_radius_m,
                                   double grasp_above_m, const std::vector<double>& plane_radii_m, bool from_left);

 private:
  Settings settings_;
  cv::Vec3f down_;
  std::vector<double> radii_;
  std::vector<double> workspace_;  // x0 x1 y0 y1 z0 z1, or empty
  DebugImages debug_;
};

}  // namespace graspflow::vision
