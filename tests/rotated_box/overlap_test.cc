// Source 004's overlap measures (Algorithm 1) on box pairs worked by hand.
#include "rotated_box/overlap.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

namespace graspflow::rotated_box {
namespace {

constexpr double kDeg = std::numbers::pi / 180;

TEST(RotatedBox, CanonicalFormHasTheLongSideFirstAndTheAngleInAHalfTurn) {
  const Box b = canonical({10, 20, 30, 60, 200 * kDeg});
  EXPECT_DOUBLE_EQ(b.w, 60);
  EXPECT_DOUBLE_EQ(b.h, 30);
  EXPECT_NEAR(b.theta, 110 * kDeg, 1e-12);  // 200 + 90 = 290 = 110 modulo 180
  EXPECT_NEAR(canonical({0, 0, 5, 2, -10 * kDeg}).theta, 170 * kDeg, 1e-12);
  // Through OpenCV's RotatedRect and back.
  const Box r = from_rotated_rect(to_rotated_rect({3, 4, 50, 20, 35 * kDeg}));
  EXPECT_NEAR(r.theta, 35 * kDeg, 1e-6);
  EXPECT_NEAR(r.w, 50, 1e-4);
}

TEST(RotatedBox, IdenticalBoxesScoreOneInEveryMeasure) {
  const Box a{100, 80, 60, 20, 40 * kDeg};
  const Overlaps<double> o = overlaps(a, a);
  EXPECT_NEAR(o.ariou, 1, 1e-12);
  EXPECT_NEAR(o.riou, 1, 1e-12);
  EXPECT_NEAR(o.gariou, 1, 1e-12);
  EXPECT_NEAR(o.griou, 1, 1e-12);
  EXPECT_NEAR(exact_iou(a, a), 1, 1e-5);
  EXPECT_NEAR(exact_giou(a, a), 1, 1e-5);
  EXPECT_NEAR(loss_griou(a, a), 0, 1e-12);
}

TEST(RotatedBox, AQuarterTurnScoresZeroForRiouAndAriouThoughTheBoxesOverlap) {
  const Box g{0, 0, 60, 20, 30 * kDeg}, p{0, 0, 60, 20, 120 * kDeg};
  EXPECT_NEAR(riou(p, g), 0, 1e-12);
  EXPECT_NEAR(ariou(p, g), 0, 1e-12);
  // The cross of two 60 x 20 boxes: 20 x 20 of 2400 - 400.
  EXPECT_NEAR(exact_iou(p, g), 400.0 / 2000, 1e-5);
  // Turned the other way by a quarter, the same (the listing's signed sine would give 2).
  EXPECT_NEAR(riou({0, 0, 60, 20, -60 * kDeg}, g), 0, 1e-12);
}

TEST(RotatedBox, TheAngleTermsAreThoseOfEquations6And7) {
  // Same centre and sides: the area term is 1, so the measures are the angle terms alone.
  const Box g{50, 50, 80, 30, 0};
  for (double deg : {5.0, 10.0, 20.0, 45.0, 80.0}) {
    const Box p{50, 50, 80, 30, deg * kDeg};
    EXPECT_NEAR(ariou(p, g), std::cos(deg * kDeg), 1e-12) << deg;
    EXPECT_NEAR(riou(p, g), 1 - std::sin(deg * kDeg), 1e-12) << deg;
    // Turned the other way, the same.
    EXPECT_NEAR(riou({50, 50, 80, 30, -deg * kDeg}, g), 1 - std::sin(deg * kDeg), 1e-12) << deg;
    // And a half turn changes nothing.
    EXPECT_NEAR(riou({50, 50, 80, 30, (deg + 180) * kDeg}, g), 1 - std::sin(deg * kDeg), 1e-12) << deg;
  }
  // RIoU falls faster than ArIoU near 0 (Fig. 4): at 10 degrees 0.83 against 0.98.
  EXPECT_LT(riou({50, 50, 80, 30, 10 * kDeg}, g), 0.85);
  EXPECT_GT(ariou({50, 50, 80, 30, 10 * kDeg}, g), 0.98);
}

TEST(RotatedBox, DisjointBoxesScoreZeroAndTheirGeneralisedFormsGoNegative) {
  // Two horizontal 10 x 10 boxes 20 apart: I = 0, U = 200, E = 30 x 10 = 300.
  const Box g{0, 0, 10, 10, 0}, p{20, 0, 10, 10, 0};
  const Overlaps<double> o = overlaps(p, g);
  EXPECT_DOUBLE_EQ(o.riou, 0);
  EXPECT_DOUBLE_EQ(o.ariou, 0);
  EXPECT_NEAR(o.griou, -100.0 / 300, 1e-12);
  EXPECT_NEAR(o.gariou, -100.0 / 300, 1e-12);
  EXPECT_NEAR(loss_griou(p, g), 1 + 100.0 / 300, 1e-12);
  EXPECT_DOUBLE_EQ(exact_iou(p, g), 0);
  EXPECT_NEAR(exact_giou(p, g), -100.0 / 300, 1e-5);
  // Farther apart, a larger loss: the loss still says which way to go when nothing overlaps.
  EXPECT_GT(loss_griou({40, 0, 10, 10, 0}, g), loss_griou(p, g));
}

TEST(RotatedBox, ABoxInsideAnotherScoresTheRatioOfTheirAreas) {
  const Box g{10, 10, 40, 20, 25 * kDeg}, p{10, 10, 20, 10, 25 * kDeg};
  EXPECT_NEAR(riou(p, g), 200.0 / 800, 1e-12);
  EXPECT_NEAR(griou(p, g), 200.0 / 800, 1e-12);  // E is the outer box: nothing spare
  EXPECT_NEAR(exact_iou(p, g), 200.0 / 800, 1e-5);
  EXPECT_NEAR(exact_giou(p, g), 200.0 / 800, 1e-5);
}

TEST(RotatedBox, WithEqualAnglesRiouIsTheExactIou) {
  // The area term is exact when the boxes are parallel, wherever they are.
  for (double deg : {0.0, 17.0, 63.0, 135.0}) {
    const Box g{100, 100, 70, 30, deg * kDeg};
    for (const cv::Point2d shift : {cv::Point2d(10, 3), cv::Point2d(-25, 12), cv::Point2d(4, -30)}) {
      const Box p{g.x + shift.x, g.y + shift.y, 55, 35, deg * kDeg};
      EXPECT_NEAR(riou(p, g), exact_iou(p, g), 1e-4) << deg << " " << shift;
      EXPECT_NEAR(ariou(p, g), exact_iou(p, g), 1e-4) << deg << " " << shift;
    }
  }
}

TEST(RotatedBox, TheTruthsFrameIsTheOneThePredictionTurnsInto) {
  // A long thin prediction across a square truth: in the square's frame the prediction is laid
  // horizontal over it, so the area term does not depend on the prediction's angle.
  const Box g{0, 0, 20, 20, 0}, p{0, 0, 40, 4, 30 * kDeg};
  const Overlaps<double> o = overlaps(p, g);
  EXPECT_NEAR(o.area_iou, 80.0 / (400 + 160 - 80), 1e-12);
  EXPECT_NEAR(o.riou, o.area_iou * (1 - std::sin(30 * kDeg)), 1e-12);
}

TEST(RotatedBox, ANearlySquareTruthIsMeasuredBothWays) {
  // An upright can: 60 x 57 px at 10 degrees. A perfect box round it described a quarter turn
  // on (57 x 60 at 100 degrees, canonically 60 x 57 at 100) is the same rectangle.
  const Box can{50, 50, 60, 57, 10 * kDeg};
  const Box seen = canonical({50, 50, 57, 60, 100 * kDeg});
  EXPECT_NEAR(seen.theta, 10 * kDeg, 1e-12) << "canonical already turns this one back";
  const Box other{50, 50, 60, 57, 100 * kDeg};  // the long side the other way: 3 px off on each side
  EXPECT_NEAR(riou(other, can), 0, 1e-12) << "Algorithm 1 alone";
  EXPECT_GT(overlap(Measure::riou, other, can), 0.9);
  EXPECT_GT(overlap(Measure::ariou, other, can), 0.9);
  // An elongated truth keeps its angle.
  const Box bottle{50, 50, 120, 40, 10 * kDeg};
  EXPECT_NEAR(overlap(Measure::riou, {50, 50, 120, 40, 100 * kDeg}, bottle), 0, 1e-12);
}

TEST(RotatedBox, MeasuresAreNamed) {
  Measure m{};
  ASSERT_TRUE(parse_measure("ariou", m));
  EXPECT_EQ(m, Measure::ariou);
  EXPECT_FALSE(parse_measure("giou", m));
  const Box g{0, 0, 10, 10, 0};
  EXPECT_DOUBLE_EQ(overlap(Measure::riou, g, g), 1);
}

}  // namespace
}  // namespace graspflow::rotated_box
