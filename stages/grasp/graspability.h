// Graspability of a point of a hanging garment (source 003, section 4.3.3): is there a
// collision-free grasp of a parallel gripper there, and how good is it.
//
// The fast test: a layer close behind the point (within `layer_m`, 3 cm, along the line of
// sight) leaves no room for a finger between the layers; without one the point passes at once.
// The exhaustive test: a virtual parallel gripper (two finger boxes and a palm, VirtualGripper)
// is placed at 4 equidistant points near the candidate and turned through every orientation in
// 18-degree steps per axis (yaw and roll over a full turn, pitch over a half: every rotation
// once, the gripper's two-fold symmetry about its approach counted once more); an orientation is
// free when no point of the cloud lies inside a finger or the palm. The cloud's points near the
// gripper come from a k-d tree (OpenCV's FLANN). Each free orientation is ranked by Eq. 7:
//
//   cost = 1 - 0.75 md / (gap / 2) - 0.25 ga / fp
//
// md: the least distance between the garment's points between the fingers and the nearer
// finger; gap: the fingers' opening; ga: the points in the grasp area (the fingertips' first
// `grasp_depth_m`); fp: the points anywhere between the fingers. Lower is better: the cloth
// centred between the fingers (md = gap / 2) and all of it in the grasp area gives 0. (The issue
// wrote md / gap; the source's equation divides by half the gap, the most md can be.)
#pragma once

#include <cmath>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/flann.hpp>

namespace graspflow::vision {

/// A simplified parallel gripper (source 003, Fig. 22), in its own frame: x the approach (the
/// fingertips at x = 0, the fingers reaching back to x = -finger_length_m, the palm behind), y
/// the closing direction (the fingers' inner faces at y = +-gap_m / 2), z across the fingers.
struct VirtualGripper {
  double gap_m = 0.06;              ///< the opening between the fingers' inner faces
  double finger_length_m = 0.05;
  double finger_width_m = 0.02;     ///< along z
  double finger_thickness_m = 0.01; ///< along y, outwards from the inner face
  double palm_depth_m = 0.03;       ///< behind the fingers
  double grasp_depth_m = 0.015;     ///< the grasp area: the fingertips' first this much

  enum class Part { Outside, Body, Between };
  /// Where a point lies, given in the frame of a placement (its grasp area's centre at the
  /// origin, the axes as above): in a finger or the palm (Body), between the fingers, where
  /// the fingers close on it (Between), or clear of the gripper.
  Part part(cv::Vec3d local) const {
    const double x = local[0] - grasp_depth_m / 2, ay = std::abs(local[1]), az = std::abs(local[2]);
    const double half = gap_m / 2;
    if (az > finger_width_m / 2 || x > 0 || x < -(finger_length_m + palm_depth_m) || ay > half + finger_thickness_m)
      return Part::Outside;
    if (x < -finger_length_m || ay >= half) return Part::Body;
    return Part::Between;
  }
  /// Between the fingers, in the grasp area (the fingertips' first grasp_depth_m)?
  bool in_grasp_area(cv::Vec3d local) const { return local[0] - grasp_depth_m / 2 >= -grasp_depth_m; }
};

/// One placement's verdict.
struct GraspTrial {
  bool free = false;
  cv::Vec3d point;       ///< where the grasp area's centre is
  cv::Matx33d rotation;  ///< the gripper's axes (columns: approach, closing, across) in the cloud's frame
  double md = 0;         ///< metres
  int ga = 0, fp = 0;
  double cost = 1;       ///< Eq. 7; 1 when nothing is between the fingers
};

/// Eq. 7 of source 003.
double graspability_cost(double md_m, double gap_m, int ga, int fp);

class Graspability {
 public:
  /// The garment's points (metres), indexed once.
  explicit Graspability(std::vector<cv::Vec3f> cloud);

  /// The fast test: no point lies between 0.5 cm and `layer_m` behind `point` along `view`
  /// (the unit line of sight) within `radius_m` of it: a finger fits behind the front layer.
  bool no_layer_behind(cv::Vec3f point, cv::Vec3f view, double layer_m = 0.03, double radius_m = 0.01) const;

  /// The gripper with its grasp area centred on `point`, turned by `rotation`.
  GraspTrial trial(const VirtualGripper& g, cv::Vec3d point, const cv::Matx33d& rotation) const;

  /// Every orientation in `step_deg` steps at `point`: the free ones, best (lowest cost) first.
  std::vector<GraspTrial> free_orientations(const VirtualGripper& g, cv::Vec3d point, double step_deg = 18) const;

  /// Source 003's test of a candidate: 4 points `spacing_m` apart along `along` (the edge),
  /// centred on `candidate`; the best free grasp of them all, or none.
  std::optional<GraspTrial> check(const VirtualGripper& g, cv::Vec3d candidate, cv::Vec3d along,
                                  double spacing_m = 0.01, double step_deg = 18) const;

  /// The orientations tried at each point (the grid of free_orientations).
  static std::vector<cv::Matx33d> orientations(double step_deg);

 private:
  /// The cloud's points within `radius` of `c`.
  std::vector<cv::Vec3f> near(cv::Vec3d c, double radius) const;

  std::vector<cv::Vec3f> cloud_;
  cv::Mat data_;  // the cloud as an N x 3 CV_32F matrix, which the index refers to
  std::unique_ptr<cv::flann::Index> index_;
};

}  // namespace graspflow::vision
