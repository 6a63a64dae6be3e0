// The fold's judge on hand-made cloth states: a perfect quarter fold passes, and a towel left
// flat, folded once, folded with a corner 5 cm out, lying off the stack or heaped fails, each
// saying why.
#include <gtest/gtest.h>

#include <cmath>

#include "fold/judge.h"

namespace graspflow::fold {
namespace {

struct Towel {
  std::vector<cv::Vec3d> positions;
  std::array<int, 4> corners{};
  double width = 0.5, length = 0.7;
};

constexpr double kLayer = 0.004;  // a towel's thickness

// A towel's nodes on a grid (u across its width, v along its length; corner 0 at (0, 0), 1 at
// (W, 0), 2 at (W, L), 3 at (0, L)), each mapped by `place(u, v)`.
template <class Place>
Towel towel(Place place, int nx = 25, int ny = 35, double width = 0.5, double length = 0.7) {
  Towel t;
  t.width = width;
  t.length = length;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) t.positions.push_back(place(width * i / (nx - 1), length * j / (ny - 1)));
  t.corners = {0, nx - 1, nx * ny - 1, nx * (ny - 1)};
  return t;
}

const StackArea kStack{};  // the folding table's top in the cell
const cv::Vec3d kOrigin(0.45, 0.40, kStack.surface_z);

cv::Vec3d on_table(double x, double y, int layers, double turn = 0.3) {
  const double c = std::cos(turn), s = std::sin(turn);
  return kOrigin + cv::Vec3d(c * x - s * y, s * x + c * y, kLayer * (layers + 0.5));
}

// Halve the length (v past L/2 folds back), then the width (u past W/2 folds back).
cv::Vec3d quarter(double u, double v, double w, double l) {
  int layers = 0;
  if (v > l / 2) v = l - v, layers += 1;
  if (u > w / 2) u = w - u, layers += 2;
  return on_table(u, v, layers);
}

FoldVerdict judge(const Towel& t) { return judge_quarter_fold(t.positions, t.corners, t.width, t.length, kStack); }

TEST(FoldJudge, APerfectQuarterFoldPasses) {
  const Towel t = towel([](double u, double v) { return quarter(u, v, 0.5, 0.7); });
  const FoldVerdict v = judge(t);
  EXPECT_TRUE(v.folded) << v.why;
  EXPECT_NEAR(v.side_a_m, 0.25, 0.005);
  EXPECT_NEAR(v.side_b_m, 0.35, 0.005);
  for (double e : v.corner_error_m) EXPECT_LT(e, 0.005);
  // All four corners meet where corner 0 lay: the fold's corner.
  EXPECT_LT(cv::norm(v.target - cv::Vec2d(kOrigin[0], kOrigin[1])), 0.005);
}

TEST(FoldJudge, ACornerTwoCentimetresOutPassesAndFiveFails) {
  for (double out : {0.02, 0.05}) {
    Towel t = towel([](double u, double v) { return quarter(u, v, 0.5, 0.7); });
    // Inwards along the folded towel's diagonal, so that its footprint stays the same.
    const cv::Vec3d inwards = on_table(1, 1, 0) - on_table(0, 0, 0);
    t.positions[t.corners[2]] += out * cv::normalize(cv::Vec3d(inwards[0], inwards[1], 0));
    const FoldVerdict v = judge(t);
    EXPECT_EQ(v.folded, out < 0.03) << out << ": " << v.why;
    if (!v.folded) {
      EXPECT_NE(v.why.find("corner 2 lies 5.0 cm"), std::string::npos) << v.why;
    }
  }
}

TEST(FoldJudge, FlatOrFoldedOnceIsNotAQuarterFold) {
  // On a stack area big enough for the towel laid flat, so that its footprint is what fails.
  StackArea whole_table = kStack;
  whole_table.x_min = 0;
  whole_table.x_max = 1.5;
  whole_table.y_min = 0;
  whole_table.y_max = 1.5;
  const auto judge = [&](const Towel& t) {
    return judge_quarter_fold(t.positions, t.corners, t.width, t.length, whole_table);
  };
  const Towel flat = towel([](double u, double v) { return on_table(u, v, 0); });
  const FoldVerdict a = judge(flat);
  EXPECT_FALSE(a.folded);
  EXPECT_NE(a.why.find("covers 50.0 cm x 70.0 cm, a quarter fold 25.0 cm x 35.0 cm"), std::string::npos) << a.why;
  const Towel half = towel([](double u, double v) { return v > 0.35 ? on_table(u, 0.7 - v, 1) : on_table(u, v, 0); });
  const FoldVerdict b = judge(half);
  EXPECT_FALSE(b.folded);
  EXPECT_NE(b.why.find("covers"), std::string::npos) << b.why;
}

TEST(FoldJudge, OffTheStackOrHeapedFails) {
  const Towel off = towel([](double u, double v) { return quarter(u, v, 0.5, 0.7) + cv::Vec3d(0, -0.6, 0); });
  const FoldVerdict a = judge(off);
  EXPECT_FALSE(a.folded);
  EXPECT_NE(a.why.find("off the stack area"), std::string::npos) << a.why;
  // A heap: the right footprint but a node 12 cm up.
  Towel heap = towel([](double u, double v) { return quarter(u, v, 0.5, 0.7); });
  heap.positions[400][2] += 0.12;
  const FoldVerdict b = judge(heap);
  EXPECT_FALSE(b.folded);
  EXPECT_NE(b.why.find("above the stack's surface"), std::string::npos) << b.why;
}

TEST(FoldJudge, WidthAndLengthMayComeEitherWay) {
  // A towel described long side first folds to the same footprint.
  Towel t = towel([](double u, double v) { return quarter(u, v, 0.7, 0.5); }, 35, 25, 0.7, 0.5);
  const FoldVerdict v = judge(t);
  EXPECT_TRUE(v.folded) << v.why;
}

}  // namespace
}  // namespace graspflow::fold
