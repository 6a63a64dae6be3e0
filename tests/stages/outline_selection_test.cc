// Source 003's grasping point selection (section 4.3.4): folds put back into the garment's frame
// and voted on across views; the rotation ends once a fold is seen in more than 6 views, and
// after a full turn the most-seen fold is taken when seen in more than 3.
#include <gtest/gtest.h>

#include <cmath>

#include "stages/grasp/outline_selection.h"

namespace graspflow::vision {
namespace {

const cv::Vec3d kGrip(0, -0.42, 1.1);

/// Where sim::ClothSim puts a point of the garment at `garment` (its frame) after the grip has
/// turned by `deg`: the offset from the grip turned about the vertical.
cv::Vec3d turned(cv::Vec3d garment, double deg) {
  const double r = deg * CV_PI / 180, c = std::cos(r), s = std::sin(r);
  const cv::Vec3d o = garment - kGrip;
  return kGrip + cv::Vec3d(o[0] * c - o[2] * s, o[1], o[0] * s + o[2] * c);
}

OutlineCandidate fold_at(cv::Vec3d camera) {
  OutlineCandidate c;
  c.fold = true;
  c.point = camera;
  return c;
}

TEST(OutlineSelection, TheGarmentFrameUndoesTheGripsTurnAndTheCameraFrameDoesIt) {
  const cv::Vec3d p(0.1, 0.2, 1.05);
  for (double deg : {0.0, 30.0, 137.0, -60.0}) {
    const GripTurn turn(kGrip, deg);
    EXPECT_LT(cv::norm(turn.to_garment(turned(p, deg)) - p), 1e-12);
    EXPECT_LT(cv::norm(turn.to_camera(p) - turned(p, deg)), 1e-12);
  }
  // A quarter turn moves the point, and undoing the wrong turn does not bring it back.
  EXPECT_GT(cv::norm(turned(p, 90) - p), 0.05);
  EXPECT_GT(cv::norm(GripTurn(kGrip, -90).to_garment(turned(p, 90)) - p), 0.05);
}

TEST(OutlineSelection, AFoldSeenInMoreThanSixViewsEndsTheRotation) {
  FoldVotes votes;
  const cv::Vec3d fold(0.08, 0.15, 1.04), other(-0.1, 0.2, 1.1);
  for (int view = 0; view < 7; ++view) {
    const double deg = view * 4.0;
    // Each sighting a little off (the cloth swings), and a second fold of the garment in the
    // even views; a horizontal edge is no vote.
    std::vector<OutlineCandidate> seen = {fold_at(turned(fold + cv::Vec3d(0.004 * (view % 3), 0, 0), deg))};
    if (view % 2 == 0) seen.push_back(fold_at(turned(other, deg)));
    OutlineCandidate edge = fold_at(turned(fold, deg));
    edge.fold = false;
    seen.push_back(edge);
    votes.add_view(view, seen, kGrip, deg);
    if (view < 6) {
      EXPECT_FALSE(votes.decided()) << "after view " << view;
    }
  }
  ASSERT_TRUE(votes.decided());
  EXPECT_EQ(votes.decided()->views, 7);
  EXPECT_EQ(votes.decided()->last_view, 6);
  EXPECT_LT(cv::norm(votes.decided()->at - fold), 0.005);
  ASSERT_EQ(votes.folds().size(), 2u);
  EXPECT_EQ(votes.folds()[1].views, 4);
}

TEST(OutlineSelection, WithoutTurningBackAFoldIsManyFolds) {
  // The same fold reported at its camera-frame place while the rotation is ignored: a quarter
  // turn later it is more than match_m away, a new fold.
  FoldVotes votes;
  const cv::Vec3d fold(0.08, 0.15, 1.04);
  votes.add_view(0, {fold_at(turned(fold, 0))}, kGrip, 0);
  votes.add_view(1, {fold_at(turned(fold, 90))}, kGrip, 0);
  EXPECT_EQ(votes.folds().size(), 2u);
}

TEST(OutlineSelection, AFoldCountsOncePerViewAndAfterAFullTurnTheMostSeenIsTaken) {
  FoldVotes votes;
  const cv::Vec3d a(0.08, 0.15, 1.04), b(-0.08, 0.25, 1.12);
  // a: two junctions of one fold in each of 4 views; b: in 3 views.
  for (int view = 0; view < 4; ++view) {
    const double deg = view * 90.0;
    std::vector<OutlineCandidate> seen = {fold_at(turned(a, deg)), fold_at(turned(a + cv::Vec3d(0, 0.01, 0), deg))};
    if (view < 3) seen.push_back(fold_at(turned(b, deg)));
    votes.add_view(view, seen, kGrip, deg);
  }
  EXPECT_FALSE(votes.decided());
  ASSERT_TRUE(votes.best());
  EXPECT_EQ(votes.best()->views, 4);
  EXPECT_LT(cv::norm(votes.best()->at - a), 0.02);

  FoldVotes seen_three;  // more than 3 views are needed
  for (int view = 0; view < 3; ++view) seen_three.add_view(view, {fold_at(turned(b, view * 90.0))}, kGrip, view * 90.0);
  EXPECT_FALSE(seen_three.best());
}

}  // namespace
}  // namespace graspflow::vision
