// Whether a trial folded its towel, judged by the simulated world's ground truth (issue 17,
// source 000 section VI-B's "success"): never by what the procedure believes.
//
// The exact test (docs/folding.md): a perfect quarter fold halves the towel's length and then
// its width, so the folded towel is a W/2 x L/2 rectangle with all four of the towel's corners
// at one corner of it. The towel is folded when
//   1. every node lies over the stack area (its x-y box, `slack_m` beyond) and no higher than
//      `max_height_m` above the area's surface (the folded towel lies flat there);
//   2. the smallest rectangle around the nodes seen from above has sides within `size_tol_m` of
//      W/2 and L/2 (in either order);
//   3. each of the four corners lies within `corner_tol_m` (3 cm), seen from above, of the
//      corner of that rectangle nearest to the four corners' centre: where the perfect fold
//      puts them.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace graspflow::fold {

struct StackArea {
  // The cell's folding table (world/cell.h: centre (0.6, 0.55), 0.8 x 0.8 m, top at 0.72 m).
  double x_min = 0.2, x_max = 1.0, y_min = 0.15, y_max = 0.95;
  double surface_z = 0.72;
};

struct FoldTest {
  double corner_tol_m = 0.03;
  double size_tol_m = 0.03;
  double slack_m = 0.02;
  double max_height_m = 0.06;
};

struct FoldVerdict {
  bool folded = false;
  std::string why;                       ///< the first condition that failed, with its numbers
  std::array<double, 4> corner_error_m{};  ///< each corner's distance from where the fold puts it
  cv::Vec2d target{0, 0};                // where the perfect fold puts the corners (x, y)
  double side_a_m = 0, side_b_m = 0;     ///< the footprint's sides, shorter first
};

/// `positions`: every node, the arms' base frame (metres); `corner_nodes`: the node of each
/// towel corner; `width_m` x `length_m`: the towel laid flat.
FoldVerdict judge_quarter_fold(const std::vector<cv::Vec3d>& positions, const std::array<int, 4>& corner_nodes,
                               double width_m, double length_m, const StackArea& stack, const FoldTest& test = {});

}  // namespace graspflow::fold
