// The fold's truth pictures (fold --pictures, fold-F-K.png): a flat towel drawn where its
// nodes are, each corner in its own colour, seen from above and from the side.
#include "fold/truth_picture.h"

#include <gtest/gtest.h>

namespace graspflow::fold {
namespace {

// A flat towel, nx x ny nodes, corner 0 at `at`, u along x and v along y.
graspflow_msgs::towel_truth_t flat_towel(const cv::Vec3d& at, double width, double length, int nx = 5, int ny = 7) {
  graspflow_msgs::towel_truth_t t{};
  t.width_m = width, t.length_m = length, t.nx = nx, t.ny = ny, t.num_nodes = nx * ny;
  for (int iy = 0; iy < ny; ++iy)
    for (int ix = 0; ix < nx; ++ix)
      t.nodes.push_back({static_cast<float>(at[0] + width * ix / (nx - 1)),
                         static_cast<float>(at[1] + length * iy / (ny - 1)), static_cast<float>(at[2])});
  const cv::Vec2d uv[4] = {{0, 0}, {width, 0}, {width, length}, {0, length}};
  for (int k = 0; k < 4; ++k) {
    t.corners[k][0] = at[0] + uv[k][0], t.corners[k][1] = at[1] + uv[k][1], t.corners[k][2] = at[2];
    t.held_by[k] = -1;
  }
  return t;
}

TEST(TruthPicture, EachCornerIsDrawnInItsColourWhereItLiesSeenFromAbove) {
  const auto towel = flat_towel({0.3, 0.3, 0.72}, 0.2, 0.3);
  TruthView view;  // x 0.2 to 1.0, y 0.15 to 0.95, 600 px a metre, the caption's 30 rows above
  const cv::Mat drawn = draw_towel_truth(towel, view, "flat");
  const cv::Vec3b colour[4] = {{40, 40, 220}, {40, 170, 40}, {220, 90, 30}, {30, 170, 230}};
  for (int k = 0; k < 4; ++k) {
    const cv::Point at(static_cast<int>((towel.corners[k][0] - 0.2) * 600),
                       30 + static_cast<int>((towel.corners[k][1] - 0.15) * 600));
    // Below the corner's number, inside its disc.
    EXPECT_EQ(drawn.at<cv::Vec3b>(at + cv::Point(0, 6)), colour[k]) << "corner " << k;
  }
  // Nothing is drawn over the table where the towel is not.
  EXPECT_EQ(drawn.at<cv::Vec3b>(30 + 400, 400), cv::Vec3b(255, 255, 255));
}

TEST(TruthPicture, SeenFromTheSideTheFlatTowelLiesAtItsHeight) {
  const auto towel = flat_towel({0.3, 0.3, 0.72}, 0.2, 0.3);
  TruthView view;
  view.floor_z = 0.70, view.ceiling_z = 1.10;
  const cv::Mat drawn = draw_towel_truth(towel, view, "flat");
  const int top_w = static_cast<int>(0.8 * 600);
  const auto white = [&](int x, int y) { return drawn.at<cv::Vec3b>(y, x) == cv::Vec3b(255, 255, 255); };
  // Along x, halfway between the corners, at z = 0.72: the towel's line; 10 cm above it: air.
  const int x = top_w + 10 + static_cast<int>((0.4 - 0.2) * 600), y = 30 + static_cast<int>((1.10 - 0.72) * 600);
  EXPECT_FALSE(white(x, y));
  EXPECT_TRUE(white(x, y - 60));
}

}  // namespace
}  // namespace graspflow::fold
