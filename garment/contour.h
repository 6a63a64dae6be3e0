// A garment's contour as the matching sees it: clockwise on the image, simplified to N points
// (source 003, section 4.2.2 and 4.2.3).
#pragma once

#include <vector>

#include <opencv2/core.hpp>

namespace graspflow::garment {

/// Twice the signed area by the shoelace formula in image coordinates (y down): positive when
/// the points run clockwise as seen on the image.
double signed_area2(const std::vector<cv::Point2d>& polygon);

/// The polygon running clockwise as seen on the image (reversed if it ran the other way).
std::vector<cv::Point2d> clockwise(std::vector<cv::Point2d> polygon);

/// The inner angle |∠ a b c| at b of a clockwise polygon that runs a, b, c: in (0, 2 pi),
/// below pi where the polygon is convex, above where it turns inward (an armpit, a crotch).
double inner_angle(cv::Point2d a, cv::Point2d b, cv::Point2d c);

/// The length of the closed polygon.
double perimeter(const std::vector<cv::Point2d>& polygon);

/// The closed polygon reduced to `n` of its own points, Douglas and Peucker's way run to a count:
/// from two points far apart, the point farthest from the chord of its span is kept, one at a
/// time, until `n` are: the points that stay are where the outline turns most. (A garment's
/// short sleeve end outweighs a long neckline's gentle dip here; removing the point of least
/// triangle area, Visvalingam's way, dropped sleeve corners for neckline points.) Fewer than
/// `n` points: returned as they are.
std::vector<cv::Point2d> simplify(const std::vector<cv::Point2d>& polygon, int n);

}  // namespace graspflow::garment
