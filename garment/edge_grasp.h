// Grasping the edge of a garment spread on a table (source 003, section 3.4, Fig. 10).
//
// A grasp point on the garment's edge (a corner, or a point of an edge the folding chose) is
// fixed, but the gripper's rotation about the table's normal is free within what the garment's
// boundary allows: the lower finger slides under the cloth from outside, so the gripper's body
// must stay off the garment while its jaws reach `bite` into it. Rotations are sampled every
// `step_deg`; the valid ones are sorted by their distance to the rotation in which the gripper
// is perpendicular to the edge (at a corner, along its bisector), so that the first one a
// motion planner accepts is the closest to perpendicular.
//
// Angles are of the gripper's approach direction in the image (or table) plane: the direction
// from outside the garment in towards the grasp point, atan2(dy, dx), y down.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

namespace graspflow::garment {

struct EdgeGraspSettings {
  double bite = 20;          ///< how far the jaws reach into the garment, in the outline's units
  double body_length = 80;   ///< the gripper's body behind the point, which must stay off the garment
  double body_width = 30;    ///< and its width
  double step_deg = 5;
};

struct EdgeGrasp {
  double approach_rad = 0;          ///< the approach direction, atan2 in the plane
  double from_perpendicular_rad = 0;  ///< its distance to the perpendicular approach, >= 0
};

/// The valid rotations at `point` of the clockwise `outline`, closest to perpendicular first;
/// empty when none is valid (the point is not on the edge, or the boundary leaves no room).
std::vector<EdgeGrasp> edge_grasps(const std::vector<cv::Point2d>& outline, cv::Point2d point,
                                   const EdgeGraspSettings& s = {});

/// The approach perpendicular to the outline at `point`: along the inward normal of the nearest
/// edge, or the inward bisector where the point is a vertex of the outline.
double perpendicular_approach(const std::vector<cv::Point2d>& outline, cv::Point2d point);

}  // namespace graspflow::garment
