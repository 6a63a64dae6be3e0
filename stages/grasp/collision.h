// Boxes and their intersection test, by GJK (libccd): the gripper's fingers and palm, the
// cloth's occupied voxels and the table are all boxes.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

namespace graspflow::vision {

struct Box {
  cv::Vec3d center;
  cv::Matx33d axes = cv::Matx33d::eye();  ///< columns: the box's unit axes
  cv::Vec3d half;                         ///< half extents along those axes

  /// The farthest point of the box along `dir` (the support function GJK needs).
  cv::Vec3d support(const cv::Vec3d& dir) const;
  std::vector<cv::Vec3d> vertices() const;
  double bounding_radius() const { return cv::norm(half); }
};

/// True when the boxes overlap. libccd's GJK with at most `max_iterations` iterations: it
/// converges in a handful for boxes, and the cap keeps a degenerate case from spinning.
bool intersects(const Box& a, const Box& b, int max_iterations = 100);

}  // namespace graspflow::vision
