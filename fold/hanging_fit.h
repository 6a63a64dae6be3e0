// The check of source 000 section IV para 5: a towel held by two grips and pulled taut hangs
// as a rectangle below them, and fitting one "to the foreground points" gives the towel's size,
// whether a short or a long side is held, and, when the fit is poor even untwisted, a mis-grasp.
//
// The foreground points here are the camera's foreground pixels carried onto the plane the
// towel hangs in: the vertical plane through the two grips (held taut at one height, cloth
// hangs straight down from the line between them; gravity and the grips fix that plane, as the
// table's known plane fixes the fold's, section IV para 6). Stereo would give the same points
// where the cloth is textured and none where it is plain; the plane gives them everywhere.
// A towel twisted at one side turns edge-on there, and its silhouette in the plane narrows and
// rises: what the untwisting search maximises (the spread, and the depth each side hangs to).
#pragma once

#include <string>

#include <opencv2/core.hpp>

#include "engine/diagnostics.h"

namespace graspflow::fold {

/// A calibrated camera: where a pixel's ray goes in the cell's frame.
struct PinholeView {
  cv::Vec3d position;    ///< the optical centre, in the cell's frame
  cv::Matx33d rotation;  ///< optical frame (x right, y down, z forward) to the cell's frame
  double focal_px = 0, cx = 0, cy = 0;
};

struct HangingRectangle {
  cv::Vec3d corners[4];  ///< the rectangle in the cell's frame: top left, top right, bottom right, bottom left
  double spread_m = 0;   ///< between the grips
  double width_m = 0;    ///< the rectangle along the grips' line
  double height_m = 0;   ///< from the grips' line down
  double left_hang_m = 0, right_hang_m = 0;  ///< how far below the line each outer quarter reaches
  double iou = 0;        ///< the silhouette in the plane against the rectangle (1: a perfect fit)
  int cells = 0;         ///< silhouette cells (`cell_m` squares)
  std::string str() const;
};

/// The rectangle fitting the foreground `mask` (CV_8U, the camera's image size, non-zero on the
/// towel) best, in the vertical plane through `left_grip` and `right_grip` (the cell's frame,
/// z up). Pixels whose ray meets the plane below `min_z` (a table), more than 3 cm above the
/// grips' line (fingers, wrists) or farther than 0.5 m beyond a grip are left out; the
/// silhouette is a grid of `cell_m` squares, a square counting when at least half the rays that
/// land in it are foreground, and only its largest connected part counts. The rectangle spans
/// the 2nd to 98th percentile of the silhouette along the line and down from it. Refused
/// ("too_little") when the silhouette has fewer than 100 cells, ("grips") when the grips are
/// less than 5 cm apart across.
Result<HangingRectangle> fit_hanging_rectangle(const cv::Mat& mask, const PinholeView& camera,
                                               const cv::Vec3d& left_grip, const cv::Vec3d& right_grip,
                                               double min_z, double cell_m = 0.01);

/// The rectangle and the grips drawn on a camera's image (BGR, modified), the foreground
/// tinted: what a check saw, for people.
void draw_hanging_fit(cv::Mat& bgr, const cv::Mat& mask, const PinholeView& camera, const HangingRectangle& fit,
                      const cv::Vec3d& left_grip, const cv::Vec3d& right_grip);

}  // namespace graspflow::fold
