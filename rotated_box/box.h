// A rotated bounding box in an image, as source 004 (section III-B, Fig. 2) draws them: a centre,
// two side lengths and the angle of the box.
//
// The form used everywhere in this project: `w` is the long side and `h` the short one (w >= h),
// `theta` the angle of the long side from the image's +x axis towards +y (clockwise on screen,
// where y points down), in radians in [0, pi). A rectangle turned by a half turn is the same
// rectangle, so angles are compared modulo pi; `canonical` brings any (w, h, theta) to this form
// (a box with w < h is the same as one with the sides swapped and a quarter turn more). Source
// 004's nine rotational anchors, 10, 30, ..., 170 degrees, are angles of this kind.
#pragma once

#include <array>
#include <cmath>
#include <numbers>

#include <opencv2/core.hpp>

namespace graspflow::rotated_box {

template <class T>
struct BoxOf {
  T x, y;      ///< centre, pixels
  T w, h;      ///< sides, pixels; w along theta
  T theta;     ///< radians
};
using Box = BoxOf<double>;

/// An angle brought to [0, pi).
inline double angle_mod_pi(double a) {
  a = std::fmod(a, std::numbers::pi);
  if (a < 0) a += std::numbers::pi;
  if (a >= std::numbers::pi) a -= std::numbers::pi;  // fmod of a tiny negative number
  return a;
}

/// The same rectangle with w >= h and theta in [0, pi).
inline Box canonical(Box b) {
  if (b.w < b.h) {
    std::swap(b.w, b.h);
    b.theta += std::numbers::pi / 2;
  }
  b.theta = angle_mod_pi(b.theta);
  return b;
}

/// The box's corners, in order round it.
inline std::array<cv::Point2d, 4> corners(const Box& b) {
  const double c = std::cos(b.theta), s = std::sin(b.theta);
  const cv::Point2d u(c * b.w / 2, s * b.w / 2), v(-s * b.h / 2, c * b.h / 2);
  const cv::Point2d m(b.x, b.y);
  return {m - u - v, m + u - v, m + u + v, m - u + v};
}

/// OpenCV's RotatedRect of the same box (its angle in degrees, same sense) and back.
inline cv::RotatedRect to_rotated_rect(const Box& b) {
  return {cv::Point2f(static_cast<float>(b.x), static_cast<float>(b.y)),
          cv::Size2f(static_cast<float>(b.w), static_cast<float>(b.h)), static_cast<float>(b.theta * 180 / std::numbers::pi)};
}
inline Box from_rotated_rect(const cv::RotatedRect& r) {
  return canonical({r.center.x, r.center.y, r.size.width, r.size.height, r.angle * std::numbers::pi / 180});
}

}  // namespace graspflow::rotated_box
