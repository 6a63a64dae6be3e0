// Average precision of rotated boxes on detections made by hand.
#include "mixed/average_precision.h"

#include <gtest/gtest.h>

namespace graspflow::mixed {
namespace {

constexpr double kDeg = CV_PI / 180;

PileObject object(ObjectKind kind, rotated_box::Box box, double hidden = 0) {
  PileObject o;
  o.kind = kind;
  o.box = box;
  o.in_view = true;
  o.hidden = hidden;
  return o;
}

Detection found(ObjectKind kind, rotated_box::Box box, double score) { return {box, kind, score}; }

const rotated_box::Box kA{100, 100, 80, 30, 20 * kDeg}, kB{300, 200, 60, 25, 120 * kDeg};

TEST(AveragePrecision, PerfectDetectionsScore100AndAMissHalvesTheRecall) {
  ScoredImage image{{found(ObjectKind::box, kA, 0.9), found(ObjectKind::box, kB, 0.8)},
                    {object(ObjectKind::box, kA), object(ObjectKind::box, kB)}};
  EXPECT_NEAR(average_precision({image}, ObjectKind::box, rotated_box::Measure::riou, 0.5), 100, 1e-9);
  const ApResult r = evaluate({image}, rotated_box::Measure::riou);
  EXPECT_NEAR(r.ap, 100, 1e-9);
  EXPECT_NEAR(r.ap75, 100, 1e-9);
  EXPECT_EQ(r.truths, 2);
  // One of the two missed: recall reaches 0.5 only (51 of the 101 points).
  image.detections.pop_back();
  EXPECT_NEAR(average_precision({image}, ObjectKind::box, rotated_box::Measure::riou, 0.5), 100.0 * 51 / 101, 1e-9);
}

TEST(AveragePrecision, AFalseDetectionCostsOnlyWhenItOutranksTheTrueOnes) {
  const rotated_box::Box nowhere{500, 400, 40, 20, 0};
  ScoredImage low{{found(ObjectKind::can, kA, 0.9), found(ObjectKind::can, nowhere, 0.1)}, {object(ObjectKind::can, kA)}};
  EXPECT_NEAR(average_precision({low}, ObjectKind::can, rotated_box::Measure::riou, 0.5), 100, 1e-9);
  ScoredImage high{{found(ObjectKind::can, kA, 0.5), found(ObjectKind::can, nowhere, 0.9)}, {object(ObjectKind::can, kA)}};
  EXPECT_NEAR(average_precision({high}, ObjectKind::can, rotated_box::Measure::riou, 0.5), 50, 1e-9);
  // The right box of the wrong kind is a false one for its kind and a miss for the other.
  ScoredImage wrong{{found(ObjectKind::cup, kA, 0.9)}, {object(ObjectKind::can, kA)}};
  EXPECT_NEAR(average_precision({wrong}, ObjectKind::can, rotated_box::Measure::riou, 0.5), 0, 1e-9);
  EXPECT_LT(average_precision({wrong}, ObjectKind::cup, rotated_box::Measure::riou, 0.5), 0) << "no cup to find";
  // Two detections of one object: the second is false.
  ScoredImage twice{{found(ObjectKind::can, kA, 0.9), found(ObjectKind::can, kA, 0.8)}, {object(ObjectKind::can, kA)}};
  const ApResult r = evaluate({twice}, rotated_box::Measure::riou);
  EXPECT_NEAR(r.ap, 100, 1e-9) << "the duplicate ranks after the whole recall";
}

TEST(AveragePrecision, TheThresholdAndTheMeasureDecide) {
  // 8 degrees off: RIoU 1 - sin 8 = 0.86, ArIoU cos 8 = 0.99, exact IoU about 0.8.
  const rotated_box::Box turned{kA.x, kA.y, kA.w, kA.h, kA.theta + 8 * kDeg};
  ScoredImage image{{found(ObjectKind::bottle, turned, 0.9)}, {object(ObjectKind::bottle, kA)}};
  EXPECT_NEAR(average_precision({image}, ObjectKind::bottle, rotated_box::Measure::riou, 0.85), 100, 1e-9);
  EXPECT_NEAR(average_precision({image}, ObjectKind::bottle, rotated_box::Measure::riou, 0.9), 0, 1e-9);
  EXPECT_NEAR(average_precision({image}, ObjectKind::bottle, rotated_box::Measure::ariou, 0.95), 100, 1e-9);
  const ApResult riou = evaluate({image}, rotated_box::Measure::riou), ariou = evaluate({image}, rotated_box::Measure::ariou);
  EXPECT_NEAR(riou.ap, 80, 1e-9) << "thresholds 0.50 to 0.85 of ten";
  EXPECT_GT(ariou.ap, riou.ap);
}

TEST(AveragePrecision, AnObjectUnderTheTowelsIsNeitherFoundNorMissed) {
  ScoredImage image{{found(ObjectKind::box, kA, 0.9), found(ObjectKind::box, kB, 0.95)},
                    {object(ObjectKind::box, kA), object(ObjectKind::box, kB, 0.9)}};
  const ApResult r = evaluate({image}, rotated_box::Measure::riou);
  EXPECT_EQ(r.truths, 1);
  EXPECT_NEAR(r.ap, 100, 1e-9) << "the detection of the hidden one is not counted against";
  image.detections.erase(image.detections.begin());
  EXPECT_NEAR(evaluate({image}, rotated_box::Measure::riou).ap, 0, 1e-9) << "the visible one is missed";
}

}  // namespace
}  // namespace graspflow::mixed
