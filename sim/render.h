// A deterministic z-buffered rasterizer for the simulated scenes: textured, lit triangles seen
// by one camera of a rectified stereo pair, with the depth of every pixel.
//
// Pinhole cameras with no distortion, as the rectified images capture.stereo_dir gives: a
// camera at (eye_x, 0, 0) looking down +z, y down. Triangles are shaded on both sides (a towel
// has two), with a directional light and an ambient term; texture coordinates are interpolated
// with perspective correction and the texture read bilinearly. A pixel is covered when its
// centre is inside a triangle (top-left rule), so two triangles that share an edge never both
// draw nor both miss a pixel of it. Plain loops over integers and doubles: the same input gives
// the same pixels on every run.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

namespace graspflow::sim {

struct Camera {
  cv::Size size{1632, 1224};
  double focal_px = 1400;
  double cx = 816, cy = 612;
  double eye_x = 0;  ///< the camera's position along x (0 left, the baseline for the right one)

  cv::Point2d project(const cv::Vec3d& p) const {
    return {focal_px * (p[0] - eye_x) / p[2] + cx, focal_px * p[1] / p[2] + cy};
  }
};

/// One object: triangles that are either textured (uv in metres, read from `texture` at
/// `texels_per_m`) or of one colour.
struct Surface {
  const std::vector<cv::Vec3d>* positions = nullptr;
  const std::vector<cv::Vec3i>* triangles = nullptr;
  const std::vector<cv::Vec2d>* uv = nullptr;  ///< per position; null for a plain colour
  const cv::Mat* texture = nullptr;            ///< CV_8UC3
  double texels_per_m = 1000;
  cv::Vec3b colour{80, 80, 80};  ///< BGR, where there is no texture
};

struct Lighting {
  cv::Vec3d towards_light{-0.3, -0.6, -1.0};  ///< from the scene to the light; normalised inside
  double ambient = 0.45;
  double diffuse = 0.65;
};

struct Rendering {
  cv::Mat bgr;      ///< CV_8UC3
  cv::Mat depth;    ///< CV_32F: z of the nearest surface, metres; 0 where only background
  cv::Mat surface;  ///< CV_8U: 1 + the index of the surface seen, 0 for the background
  cv::Mat uv;       ///< CV_32FC2: the texture coordinates (m) seen, NaN where the surface has none; only on request
};

/// `with_uv`: also fill Rendering::uv (an extra 16 MB at 2 Mpx, only the ground truth needs it).
Rendering render(const std::vector<Surface>& surfaces, const Camera& camera, const Lighting& light,
                 cv::Vec3b background, bool with_uv = false);

/// Triangles of a box (a gripper's fingers, an arm's wrist): centre, half sizes along x, y, z,
/// turned by `yaw_deg` about the vertical axis through the centre. Appends to the arrays.
void append_box(const cv::Vec3d& centre, const cv::Vec3d& half, double yaw_deg, std::vector<cv::Vec3d>& positions,
                std::vector<cv::Vec3i>& triangles);

}  // namespace graspflow::sim
