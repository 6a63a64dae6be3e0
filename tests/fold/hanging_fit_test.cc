// The untwist's rectangle fit (fold/hanging_fit.h) on silhouettes drawn through a camera placed
// as the cell's stereo pair: a towel hanging taut from two corners fits its rectangle, with its
// size; one hung by a corner and a point of its edge (a mis-grasp) fits poorly; one twisted at
// a side hangs shallower there; a table in view below the towel is left out.
#include <gtest/gtest.h>

#include <vector>

#include <opencv2/imgproc.hpp>

#include "fold/hanging_fit.h"
#include "stages/opencv_threads.h"

namespace graspflow::fold {
namespace {

// The cell's stereo left eye: at (-0.6, 0.05, 1.3), looking along +x (optical z), image x to
// the cell's -y, image y to -z.
PinholeView camera() {
  PinholeView v;
  v.position = {-0.6, 0.05, 1.3};
  v.rotation = cv::Matx33d(0, 0, 1,  //
                           -1, 0, 0,  //
                           0, -1, 0);
  v.focal_px = 1400;
  v.cx = 816;
  v.cy = 612;
  return v;
}

cv::Point project(const PinholeView& v, const cv::Vec3d& p) {
  const cv::Vec3d o = v.rotation.t() * (p - v.position);
  return {static_cast<int>(std::lround(v.focal_px * o[0] / o[2] + v.cx)),
          static_cast<int>(std::lround(v.focal_px * o[1] / o[2] + v.cy))};
}

// A mask of the polygon `corners` (cell points) as the camera sees it.
cv::Mat draw(const std::vector<cv::Vec3d>& corners) {
  const PinholeView v = camera();
  std::vector<cv::Point> image;
  for (const cv::Vec3d& c : corners) image.push_back(project(v, c));
  cv::Mat mask(1224, 1632, CV_8U, cv::Scalar(0));
  cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{image}, cv::Scalar(255));
  return mask;
}

// OpenCV's own thread pool off, as in every graspflow process (the stages turn it off when they
// open): its TBB threads are not the engine's, and ThreadSanitizer cannot see their joins.
struct HangingFit : ::testing::Test {
  void SetUp() override { vision::use_engine_threads_only(); }
};

const cv::Vec3d kLeft(0.7, 0.22, 1.65), kRight(0.7, -0.22, 1.65);  // 44 cm apart
constexpr double kTable = 0.75;

// A 50 x 70 cm towel hanging in the grips' plane, its top edge 3 cm beyond each grip.
std::vector<cv::Vec3d> hanging_towel(double left_depth = 0.7, double right_depth = 0.7) {
  return {{0.7, 0.25, 1.66}, {0.7, -0.25, 1.66}, {0.7, -0.25, 1.66 - right_depth}, {0.7, 0.25, 1.66 - left_depth}};
}

TEST_F(HangingFit, ATowelHeldByTwoCornersFitsItsRectangle) {
  auto fit = fit_hanging_rectangle(draw(hanging_towel()), camera(), kLeft, kRight, kTable);
  ASSERT_TRUE(fit) << fit.message();
  EXPECT_GT(fit->iou, 0.9) << fit->str();
  EXPECT_NEAR(fit->width_m, 0.5, 0.03) << fit->str();
  EXPECT_NEAR(fit->height_m, 0.7, 0.03) << fit->str();
  EXPECT_NEAR(fit->spread_m, 0.44, 1e-9);
  EXPECT_NEAR(fit->left_hang_m, fit->right_hang_m, 0.02) << fit->str();
  EXPECT_LT(fit->width_m, fit->height_m) << "held by the short side";
}

TEST_F(HangingFit, AMisGraspHangsAsNoRectangle) {
  // Held by a corner and a point of the far edge: the cloth hangs as a point-down diamond.
  const std::vector<cv::Vec3d> diamond = {{0.7, 0.25, 1.66}, {0.7, -0.25, 1.66}, {0.7, -0.1, 1.2}, {0.7, 0.05, 0.85}};
  auto fit = fit_hanging_rectangle(draw(diamond), camera(), kLeft, kRight, kTable);
  ASSERT_TRUE(fit) << fit.message();
  EXPECT_LT(fit->iou, 0.7) << fit->str() << " (the trial calls a fit under 0.8 poor)";
}

TEST_F(HangingFit, ATwistedSideHangsShallower) {
  // Twisted at the right grip, that side of the towel turns edge-on and hangs 20 cm shorter.
  auto fit = fit_hanging_rectangle(draw(hanging_towel(0.7, 0.5)), camera(), kLeft, kRight, kTable);
  ASSERT_TRUE(fit) << fit.message();
  EXPECT_GT(fit->left_hang_m - fit->right_hang_m, 0.15) << fit->str();
}

TEST_F(HangingFit, TheTableBelowIsLeftOut) {
  cv::Mat mask = draw(hanging_towel());
  // A table top across the bottom of the view, touching the towel's foot.
  mask |= draw({{0.3, 0.6, 0.72}, {0.3, -0.6, 0.72}, {1.1, -0.6, 0.72}, {1.1, 0.6, 0.72}});
  const cv::Mat table_only = draw({{0.3, 0.6, 0.72}, {0.3, -0.6, 0.72}, {1.1, -0.6, 0.72}, {1.1, 0.6, 0.72}});
  ASSERT_GT(cv::countNonZero(table_only), 1000) << "the table is in view";
  auto fit = fit_hanging_rectangle(mask, camera(), kLeft, kRight, kTable);
  ASSERT_TRUE(fit) << fit.message();
  EXPECT_NEAR(fit->height_m, 0.7, 0.03) << fit->str();
  EXPECT_GT(fit->iou, 0.9) << fit->str();
}

TEST_F(HangingFit, TooLittleClothIsRefused) {
  const cv::Mat speck = draw({{0.7, 0.02, 1.6}, {0.7, -0.02, 1.6}, {0.7, -0.02, 1.56}, {0.7, 0.02, 1.56}});
  auto fit = fit_hanging_rectangle(speck, camera(), kLeft, kRight, kTable);
  ASSERT_FALSE(fit);
  EXPECT_EQ(fit.status().reason(), "too_little") << fit.message();
  auto together = fit_hanging_rectangle(draw(hanging_towel()), camera(), kLeft, {0.7, 0.21, 1.65}, kTable);
  ASSERT_FALSE(together);
  EXPECT_EQ(together.status().reason(), "grips");
}

}  // namespace
}  // namespace graspflow::fold
