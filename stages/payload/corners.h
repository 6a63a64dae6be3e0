// Corners of the cloth: in the image, in 3-D, and the grasps planned at them.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "engine/packet.h"

namespace graspflow::vision {

/// A corner fitted to border points (source 000, section III-C).
struct Corner2D {
  cv::Point2f tip;
  cv::Point2f ray_a, ray_b;  ///< unit directions of the two sides, from the tip
  float side_a = 0, side_b = 0;  ///< px
  float size = 0;                ///< the shorter side, px
  int inliers = 0;
  float angle_deg() const;
};

using Corners2D = std::vector<Corner2D>;

/// A corner placed in 3-D by a plane fit (source 000, section III-D); camera frame, metres.
struct Corner3D {
  Corner2D image;
  cv::Vec3d tip;
  cv::Vec3d ray_a, ray_b;  ///< unit, in the fitted plane
  cv::Vec3d normal;        ///< unit, towards the camera
  bool accepted = false;
  std::string rejected_because;  ///< empty when accepted
};

using Corners3D = std::vector<Corner3D>;

/// A grasp at a corner: where the gripper closes and from where it approaches.
struct GraspCandidate {
  cv::Vec3d position;   ///< camera frame, metres
  cv::Vec3d approach;   ///< unit: the direction the gripper moves in to grasp
  cv::Vec3d closing;    ///< unit: the direction the fingers close along
  int corner = -1;      ///< index into the Corners3D it came from
  double score = 0;     ///< higher is better; candidates are sorted by it
  double opening_m = 0.06;  ///< finger opening before closing

  // Filled in by grasp.filter:
  bool checked = false;
  bool feasible = false;
  std::string rejected_because;  ///< empty when feasible
  std::string arm;               ///< the arm that takes it
  cv::Vec3d base_position, base_approach, base_closing;  ///< the pose in that arm's base frame
};

using GraspCandidates = std::vector<GraspCandidate>;

}  // namespace graspflow::vision

GRASPFLOW_PORT_TYPE(graspflow::vision::Corners2D, "corners2d")
GRASPFLOW_PORT_TYPE(graspflow::vision::Corners3D, "corners3d")
GRASPFLOW_PORT_TYPE(graspflow::vision::GraspCandidates, "grasps")
