// corners.ransac on flat corners of known tip and angle (source 000, section III-C).
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "engine/registry.h"
#include "stages/corners/ransac.h"
#include "stages/payload/image.h"
#include "stages/segment/chroma_key.h"

namespace graspflow::vision {
namespace {

constexpr double kPi = 3.14159265358979323846;

cv::Point2f unit(double deg) { return {static_cast<float>(std::cos(deg * kPi / 180)), static_cast<float>(std::sin(deg * kPi / 180))}; }

/// A circular sector: one corner at `tip` with sides of 500 px at `rotation` and
/// `rotation + angle` degrees, closed by an arc. The arc is too curved to make a side of
/// l_min with the inlier distance used, so the tip is the shape's only corner.
cv::Mat sector(cv::Point2f tip, double rotation, double angle) {
  cv::Mat mask = cv::Mat::zeros(1400, 1400, CV_8U);
  std::vector<cv::Point> poly;  // at 1/16 px precision, so that the tip is where it is meant to be
  const auto add = [&](cv::Point2f p) {
    poly.emplace_back(static_cast<int>(std::lround(p.x * 16)), static_cast<int>(std::lround(p.y * 16)));
  };
  add(tip);
  for (double d = 0; d <= angle + 1e-9; d += angle / 400) add(tip + unit(rotation + d) * 500.0f);
  cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{poly}, cv::Scalar(255), cv::LINE_AA, 4);
  cv::threshold(mask, mask, 127, 255, cv::THRESH_BINARY);
  return mask;
}

CornerSearch search_at_1632() {
  // The paper's values scaled to 1632x1224, as the stage does for that size.
  CornerSearch s;
  const double k = 0.3696;
  s.d_inlier_px = 25 * k;
  s.l_gap_px = 45 * k;
  s.l_min_px = 300 * k;
  return s;
}

struct Case {
  double rotation, angle;
};

class FlatCorner : public ::testing::TestWithParam<Case> {};

TEST_P(FlatCorner, TipWithin2PxAndAngleWithin2Degrees) {
  const auto [rotation, angle] = GetParam();
  const cv::Point2f tip(700.3f, 690.7f);
  const cv::Mat mask = sector(tip, rotation, angle);
  const auto edges = ChromaKeySegment::boundary(mask, 3.0, 24);
  ASSERT_GT(edges.size(), 1000u);
  const Corners2D corners = fit_corners(edges, search_at_1632(), 7);
  ASSERT_FALSE(corners.empty());
  // The sector's one corner.
  const Corner2D* best = &corners[0];
  EXPECT_LT(cv::norm(best->tip - tip), 2.0) << "tip at " << best->tip << ", rotation " << rotation;
  EXPECT_NEAR(best->angle_deg(), angle, 2.0) << "rotation " << rotation;
  EXPECT_GT(best->size, 400.0f);  // both sides are 500 px long
}

INSTANTIATE_TEST_SUITE_P(Rotations, FlatCorner,
                         ::testing::Values(Case{0, 90}, Case{17, 90}, Case{45, 90}, Case{73, 70}, Case{120, 100},
                                           Case{200, 60}, Case{290, 105}));

TEST(FitCorners, SameSeedSameCorners) {
  const auto edges = ChromaKeySegment::boundary(sector({700, 700}, 30, 80), 3.0, 24);
  const Corners2D a = fit_corners(edges, search_at_1632(), 11), b = fit_corners(edges, search_at_1632(), 11);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].tip, b[i].tip);
}

TEST(FitCorners, AnglesOutsideTheRangeAreNotCorners) {
  // A rhombus of 150 and 30 degree corners has no corner in [45, 110] degrees.
  cv::Mat mask = cv::Mat::zeros(1400, 1400, CV_8U);
  const cv::Point2f t(300, 700), a = unit(-15) * 500.0f, b = unit(15) * 500.0f;
  std::vector<cv::Point> poly;
  for (cv::Point2f p : {t, t + a, t + a + b, t + b}) poly.emplace_back(p);
  cv::fillConvexPoly(mask, poly, cv::Scalar(255));
  EXPECT_TRUE(fit_corners(ChromaKeySegment::boundary(mask, 3.0, 24), search_at_1632(), 3).empty());
}

TEST(FitCorners, ShortSidesAreNotCorners) {
  cv::Mat mask = cv::Mat::zeros(600, 600, CV_8U);
  cv::rectangle(mask, cv::Rect(250, 250, 80, 80), cv::Scalar(255), -1);  // sides shorter than l_min
  EXPECT_TRUE(fit_corners(ChromaKeySegment::boundary(mask, 3.0, 24), search_at_1632(), 1).empty());
}

TEST(FitCorners, ATipOutsideTheImageIsNotACorner) {
  // The sector's tip at (700, 690); an image that ends at row 650 leaves the tip outside it
  // although the sides' points (the part of the shape inside) would still meet there.
  const auto all = ChromaKeySegment::boundary(sector({700.3f, 690.7f}, 225, 90), 3.0, 24);
  std::vector<EdgePoint> above;
  for (const EdgePoint& e : all)
    if (e.position.y < 650) above.push_back(e);
  CornerSearch s = search_at_1632();
  ASSERT_FALSE(fit_corners(above, s, 5).empty()) << "unbounded, the extrapolated tip is found";
  s.image = cv::Size(1400, 650);
  for (const Corner2D& c : fit_corners(above, s, 5)) EXPECT_LT(c.tip.y, 650.0f) << "tip " << c.tip;
}

/// The stage's corners for one frame of `border`, with `grips` as the frame's info (if any).
Corners2D stage_corners(const BorderMap& border, double grip_radius_px, const std::vector<cv::Point2f>* grips) {
  const StageType* type = StageRegistry::global().find("corners.ransac");
  Params p = Params::defaults(type->contract.params);
  p.set("grip_radius_px", grip_radius_px);
  RansacCorners stage;
  EXPECT_TRUE(stage.open(p).is_ok());
  std::vector<std::vector<Packet>> inputs(type->contract.inputs.size());
  inputs[type->contract.input_index("border")] = {Packet::make(border, 0, {})};
  if (grips) {
    FrameInfo info;
    info.grips = *grips;
    inputs[type->contract.input_index("info")] = {Packet::make(info, 0, {})};
  }
  FrameContext frame(type->contract, 0, {}, std::move(inputs), nullptr);
  EXPECT_TRUE(stage.process(frame).is_ok());
  const Packet& out = frame.outputs()[0];
  return out.empty() ? Corners2D{} : out.get<Corners2D>();
}

TEST(RansacCornersStage, CornersWhereTheGripperHoldsTheClothAreDropped) {
  // At 1400x1400 a length at 3312x4416 is multiplied by 0.2536: 500 px there is 127 px here.
  BorderMap border;
  border.score = cv::Mat(1400, 1400, CV_32F, cv::Scalar(0));
  border.points = ChromaKeySegment::boundary(sector({700.3f, 690.7f}, 17, 90), 3.0, 24);
  const std::vector<cv::Point2f> near{{760, 700}}, far{{760, 900}};
  ASSERT_FALSE(stage_corners(border, 500, nullptr).empty()) << "no grip known: the corner stays";
  EXPECT_FALSE(stage_corners(border, 0, &near).empty()) << "grip_radius_px 0: the corner stays";
  EXPECT_FALSE(stage_corners(border, 500, &far).empty()) << "a grip 210 px away is outside 127 px";
  EXPECT_TRUE(stage_corners(border, 500, &near).empty()) << "a grip 60 px from the tip drops it";
}

}  // namespace
}  // namespace graspflow::vision
