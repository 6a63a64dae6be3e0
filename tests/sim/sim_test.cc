// The simulated scenes: determinism, the ground truth against the geometry, the labelling rule
// on hand-built scenes, self-collision.
#include <gtest/gtest.h>

#include <random>

#include "garment/contour.h"
#include "sim/spread_garment.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "sim/cloth.h"
#include "sim/scene.h"

namespace graspflow::sim {
namespace {

SceneSpec small_scene(uint64_t seed) {
  SceneSpec spec;
  spec.rig.size = cv::Size(408, 306);
  spec.rig.focal_px = 350;
  spec.towel.resolution = 16;
  spec.sim.drop_s = 0.6;
  spec.sim.turn_s = 0.1;
  spec.sim.settle_s = 0.2;
  spec.seed = seed;
  return spec;
}

TEST(Scene, SameSeedGivesTheSamePixelsAndTruth) {
  View views[3];
  for (int run = 0; run < 3; ++run) {
    Scene scene(small_scene(run < 2 ? 5 : 6));
    scene.settle();
    scene.turn(12);
    views[run] = scene.render_view(scene.pose(), 1);
  }
  EXPECT_EQ(cv::norm(views[0].left, views[1].left, cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(views[0].right, views[1].right, cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(views[0].truth.depth, views[1].truth.depth, cv::NORM_INF), 0);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(views[0].truth.corners[k].position, views[1].truth.corners[k].position);
  EXPECT_GT(cv::norm(views[0].left, views[2].left, cv::NORM_L1), 0) << "another seed, another scene";
}

TEST(Scene, TruthAgreesWithTheCamerasAndTheDepthMap) {
  Scene scene(small_scene(3));
  scene.settle();
  const View view = scene.render_view(scene.pose(), 0);
  int checked = 0;
  for (const CornerTruth& c : view.truth.corners) {
    const cv::Point2d l = scene.left_camera().project(c.position), r = scene.right_camera().project(c.position);
    EXPECT_LT(cv::norm(l - c.left), 0.5);
    EXPECT_LT(cv::norm(r - c.right), 0.5);
    EXPECT_NEAR(c.left.y, c.right.y, 1e-9) << "rectified: same row in both images";
    EXPECT_NEAR(c.left.x - c.right.x, 350 * 0.1 / c.position[2], 1e-6) << "disparity = f b / z";
    if (c.against_background) {
      // A visible corner is on the towel's silhouette: some depth nearby is the corner's own.
      const int x = static_cast<int>(std::lround(c.left.x)), y = static_cast<int>(std::lround(c.left.y));
      float nearest = 1e9f;
      for (int dy = -2; dy <= 2; ++dy)
        for (int dx = -2; dx <= 2; ++dx) {
          const float d = view.truth.depth.at<float>(std::clamp(y + dy, 0, 305), std::clamp(x + dx, 0, 407));
          if (d > 0) nearest = std::min(nearest, std::abs(d - static_cast<float>(c.position[2])));
        }
      EXPECT_LT(nearest, 0.02);
      ++checked;
    }
    EXPECT_TRUE(!c.held || !c.against_background) << "a held corner is never a positive";
  }
  EXPECT_TRUE(view.truth.corners[0].held) << "the default grip holds corner 0";
}

// The share of towel pixels whose true flow is defined, and the largest |flow| among them.
struct FlowTally {
  double defined = 0, largest_px = 0;
};
FlowTally tally(const cv::Mat& flow, const ViewTruth& truth) {
  int towel = 0, defined = 0;
  FlowTally out;
  for (int y = 0; y < flow.rows; ++y)
    for (int x = 0; x < flow.cols; ++x) {
      if (!std::isfinite(truth.cloth_uv.at<cv::Vec2f>(y, x)[0])) {
        EXPECT_FALSE(std::isfinite(flow.at<cv::Vec2f>(y, x)[0])) << "flow off the towel at " << x << "," << y;
        continue;
      }
      ++towel;
      const cv::Vec2f f = flow.at<cv::Vec2f>(y, x);
      if (!std::isfinite(f[0])) continue;
      ++defined;
      out.largest_px = std::max(out.largest_px, cv::norm(f));
    }
  out.defined = towel ? static_cast<double>(defined) / towel : 0;
  return out;
}

TEST(Scene, FlowTruthIsZeroWhereNothingMoved) {
  SceneSpec spec = small_scene(4);
  spec.truth_maps = true;
  Scene scene(spec);
  scene.settle();
  const Pose pose = scene.pose();
  const View view = scene.render_view(pose, 0);
  const FlowTally t = tally(scene.flow_truth(pose, view.truth, pose, view.truth), view.truth);
  EXPECT_GT(t.defined, 0.98) << "every point the view shows was seen in the same view";
  EXPECT_LT(t.largest_px, 0.6) << "at most half a pixel: the nearest pixel's centre";
}

TEST(Scene, FlowTruthLeadsToWhereThePreviousViewShowsTheSameCloth) {
  SceneSpec spec = small_scene(4);
  spec.truth_maps = true;
  Scene scene(spec);
  scene.settle();
  const Pose before = scene.pose();
  const View first = scene.render_view(before, 0);
  scene.turn(12);
  const Pose after = scene.pose();
  const View second = scene.render_view(after, 1);
  const cv::Mat flow = scene.flow_truth(after, second.truth, before, first.truth);
  const FlowTally t = tally(flow, second.truth);
  EXPECT_GT(t.defined, 0.7) << "most of the cloth stays in view over 12 degrees";
  EXPECT_LT(t.defined, 1.0) << "a turn hides some cloth and shows some";
  EXPECT_GT(t.largest_px, 2.0) << "the towel moved";
  // The flow comes from the cloth's previous 3-D positions, not from matching: check it
  // against the previous view's towel coordinates, searched within 4 px of where it leads.
  const cv::Mat& seen = first.truth.cloth_uv;
  int defined = 0, near = 0;
  for (int y = 0; y < flow.rows; ++y)
    for (int x = 0; x < flow.cols; ++x) {
      const cv::Vec2f f = flow.at<cv::Vec2f>(y, x);
      if (!std::isfinite(f[0])) continue;
      const cv::Vec2f uv = second.truth.cloth_uv.at<cv::Vec2f>(y, x);
      const float tx = x + f[0], ty = y + f[1];
      double best = 1e9;
      cv::Point2f at;
      for (int qy = static_cast<int>(ty) - 4; qy <= static_cast<int>(ty) + 4; ++qy)
        for (int qx = static_cast<int>(tx) - 4; qx <= static_cast<int>(tx) + 4; ++qx) {
          if (qx < 0 || qy < 0 || qx >= seen.cols || qy >= seen.rows) continue;
          const double d = cv::norm(seen.at<cv::Vec2f>(qy, qx) - uv);
          if (d < best) best = d, at = cv::Point2f(qx, qy);
        }
      ++defined;
      if (std::hypot(at.x - tx, at.y - ty) <= 1.5) ++near;
    }
  ASSERT_GT(defined, 0);
  EXPECT_GT(static_cast<double>(near) / defined, 0.95) << "the same cloth is seen within 1.5 px of the flow's end";
}

TEST(Scene, HemMapIsZeroAtTheCornersAndGrowsInward) {
  SceneSpec spec = small_scene(3);
  spec.truth_maps = true;
  Scene scene(spec);
  scene.settle();
  const View view = scene.render_view(scene.pose(), 0);
  const cv::Mat& hem = view.truth.hem_m;
  ASSERT_EQ(hem.size(), view.left.size());
  ASSERT_EQ(hem.type(), CV_32F);
  const double half_width = scene.spec().towel.width_m / 2;
  int checked = 0;
  for (const CornerTruth& c : view.truth.corners) {
    if (!c.against_background) continue;
    // The cloth seen next to a visible corner is the corner itself: on the hem.
    const int x = static_cast<int>(std::lround(c.left.x)), y = static_cast<int>(std::lround(c.left.y));
    float nearest = 1e9f;
    for (int dy = -2; dy <= 2; ++dy)
      for (int dx = -2; dx <= 2; ++dx) {
        const float h = hem.at<float>(std::clamp(y + dy, 0, hem.rows - 1), std::clamp(x + dx, 0, hem.cols - 1));
        if (h >= 0) nearest = std::min(nearest, h);
      }
    EXPECT_LT(nearest, 0.01);
    ++checked;
  }
  EXPECT_GT(checked, 0);
  double most = 0;
  for (int y = 0; y < hem.rows; ++y)
    for (int x = 0; x < hem.cols; ++x) {
      const float h = hem.at<float>(y, x);
      if (view.truth.depth.at<float>(y, x) == 0) {
        EXPECT_EQ(h, -1.0f) << "background at " << x << "," << y;
      }
      most = std::max(most, static_cast<double>(h));
    }
  EXPECT_GT(most, half_width * 0.5) << "the middle of the towel is far from every hem";
  EXPECT_LE(most, half_width + 1e-6) << "no point is farther from a hem than half the width";
  Scene without(small_scene(3));
  without.settle();
  EXPECT_TRUE(without.render_view(without.pose(), 0).truth.hem_m.empty()) << "only on request";
}

// A flat square 0.2 m wide at z = 1 m, seen straight on.
struct Square {
  std::vector<cv::Vec3d> positions{{-0.1, -0.1, 1}, {0.1, -0.1, 1}, {0.1, 0.1, 1}, {-0.1, 0.1, 1}};
  std::vector<cv::Vec3i> triangles{{0, 1, 2}, {0, 2, 3}};
  Camera camera;
  Rendering seen;
  Square() {
    camera.size = cv::Size(400, 300);
    camera.focal_px = 400;
    camera.cx = 200;
    camera.cy = 150;
    Surface s;
    s.positions = &positions;
    s.triangles = &triangles;
    seen = render({s}, camera, Lighting{}, cv::Vec3b(0, 255, 0));
  }
};

TEST(AgainstBackground, ACornerOfTheSilhouetteIsOne) {
  Square sq;
  EXPECT_TRUE(against_background(sq.seen, sq.camera, {0.1, 0.1, 1}));
  EXPECT_TRUE(against_background(sq.seen, sq.camera, {-0.1, -0.1, 1}));
}

TEST(AgainstBackground, ACornerInFrontOfTheClothIsNot) {
  Square sq;
  // A corner lying on the cloth, 5 mm in front of it, in the middle: cloth all around.
  EXPECT_FALSE(against_background(sq.seen, sq.camera, {0.0, 0.0, 0.995}));
}

TEST(AgainstBackground, ACornerBehindTheClothIsNot) {
  Square sq;
  EXPECT_FALSE(against_background(sq.seen, sq.camera, {0.0, 0.0, 1.2})) << "hidden";
  EXPECT_FALSE(against_background(sq.seen, sq.camera, {0.1, 0.1, 1.2}))
      << "behind the square's corner: hidden although background is near";
}

TEST(AgainstBackground, ACornerOutsideTheImageIsNot) {
  Square sq;
  EXPECT_FALSE(against_background(sq.seen, sq.camera, {1.0, 0.0, 1.0}));
  EXPECT_FALSE(against_background(sq.seen, sq.camera, {0.0, 0.0, -1.0}));
}

TEST(Render, SharedEdgesAreDrawnOnceAndDepthIsExact) {
  Square sq;
  // The square covers x in [160, 240], y in [110, 190] at z = 1: 81 x 81 pixel centres or 80 x 80
  // depending on the edge rule, never a gap or a double on the diagonal.
  const int covered = cv::countNonZero(sq.seen.surface);
  EXPECT_GE(covered, 80 * 80);
  EXPECT_LE(covered, 81 * 81);
  EXPECT_FLOAT_EQ(sq.seen.depth.at<float>(150, 200), 1.0f);
  EXPECT_EQ(sq.seen.depth.at<float>(10, 10), 0.0f);
}

// Smallest distance between two nodes more than two cells apart on the cloth.
double closest_far_pair(const ClothMesh& mesh, int nx) {
  double closest = 1e9;
  for (size_t i = 0; i < mesh.positions.size(); ++i)
    for (size_t j = i + 1; j < mesh.positions.size(); ++j) {
      const int a = static_cast<int>(i), b = static_cast<int>(j);
      if (std::abs(a % nx - b % nx) <= 2 && std::abs(a / nx - b / nx) <= 2) continue;
      closest = std::min(closest, cv::norm(mesh.positions[i] - mesh.positions[j]));
    }
  return closest;
}

TEST(ClothSim, SelfCollisionKeepsLayersApart) {
  TowelSpec towel;
  towel.resolution = 30;
  GripSpec grip;
  grip.kind = GripKind::Point;
  grip.point_uv = {0.2, 0.3};  // the middle: the two halves hang against each other
  SimSettings on, off;
  on.drop_s = off.drop_s = 2.0;
  off.thickness = 0;
  ClothSim with(towel, grip, on, 9), without(towel, grip, off, 9);
  with.drop();
  without.drop();
  const ClothMesh m = with.mesh();
  const int nx = m.corner_nodes[1] + 1;
  const double spacing = towel.length_m / (towel.resolution - 1);
  EXPECT_GT(with.self_contacts(), 0u);
  EXPECT_EQ(without.self_contacts(), 0u);
  EXPECT_GT(closest_far_pair(m, nx), 0.5 * on.thickness * spacing);
}

// Two layers of the cloth resting on each other stay still: the self-collision's push neither
// adds speed nor fights the links (it did when it ran before them: 3 to 4 mm of trembling a view),
// nor pushes offset layers sideways (0.195 mm a view when it pushed along the line between nodes,
// 0.047 mm along the layers' normal).
TEST(ClothSim, LayersInContactComeToRest) {
  TowelSpec towel;
  towel.resolution = 30;
  GripSpec grip;
  grip.kind = GripKind::Point;
  grip.point_uv = {0.2, 0.3};
  SimSettings s;
  ClothSim sim(towel, grip, s, 9);
  sim.drop();
  const uint64_t contacts = sim.self_contacts();
  const ClothMesh before = sim.mesh();
  sim.turn(0);  // a view's settling time, the grip still
  const ClothMesh after = sim.mesh();
  double moved = 0;
  for (size_t i = 0; i < before.positions.size(); ++i) moved += cv::norm(after.positions[i] - before.positions[i]);
  moved /= static_cast<double>(before.positions.size());
  std::printf("mean node motion over a view: %.3f mm; contacts in it: %llu\n", 1000 * moved,
              static_cast<unsigned long long>(sim.self_contacts() - contacts));
  EXPECT_GT(sim.self_contacts(), contacts) << "the layers are in contact";
  EXPECT_LT(moved, 0.1e-3);
}

TEST(ClothSim, TurningTheGripTurnsTheTowel) {
  TowelSpec towel;
  towel.resolution = 12;
  GripSpec grip;  // by corner 0
  SimSettings s;
  s.drop_s = 1.0;
  ClothSim sim(towel, grip, s, 2);
  sim.drop();
  const ClothMesh before = sim.mesh();
  sim.turn(90);
  const ClothMesh after = sim.mesh();
  EXPECT_NEAR(sim.rotation_deg(), 90, 1e-6);
  // The held nodes turned 90 degrees about the vertical through the grip.
  for (int n : before.held_nodes) {
    const cv::Vec3d a = before.positions[n] - grip.position, b = after.positions[n] - grip.position;
    EXPECT_NEAR(b[0], -a[2], 1e-4);
    EXPECT_NEAR(b[2], a[0], 1e-4);
    EXPECT_NEAR(b[1], a[1], 1e-4);
  }
  // The cloth's centre of mass stays under the grip (it hangs), and its horizontal spread turned.
  cv::Vec3d centre(0, 0, 0);
  for (const auto& p : after.positions) centre += p;
  centre /= static_cast<double>(after.positions.size());
  EXPECT_GT(centre[1], grip.position[1]) << "below the grip";
}

/// Mean angle (degrees) between consecutive segments along the towel's four sides: 0 for
/// straight edges.
double edge_bending_deg(const ClothMesh& m) {
  const int nx = m.corner_nodes[1] + 1, ny = static_cast<int>(m.positions.size()) / nx;
  double sum = 0;
  int count = 0;
  for (const GridSide& side : grid_sides(nx, ny))
    for (int k = 1; k + 1 < side.count; ++k) {
      const auto at = [&](int i) { return m.positions[static_cast<size_t>(side.first + i * side.step)]; };
      const cv::Vec3d a = at(k) - at(k - 1), b = at(k + 1) - at(k);
      sum += std::acos(std::clamp(a.dot(b) / (cv::norm(a) * cv::norm(b)), -1.0, 1.0)) * 180 / CV_PI;
      ++count;
    }
  return sum / count;
}

TEST(ClothSim, SewnHemsKeepTheEdgesStraighterThanTheCloth) {
  GripSpec grip;
  grip.kind = GripKind::Point;
  grip.point_uv = {0.15, 0.2};
  SimSettings s;
  s.drop_s = 2.0;
  double bending[2];
  for (int hem = 0; hem < 2; ++hem) {
    TowelSpec towel;
    towel.resolution = 24;
    towel.bending_length_m = 0.015;  // limp cloth: the hems have the more to do
    towel.hem = hem ? 0.9 : 0.0;
    ClothSim sim(towel, grip, s, 4);
    sim.drop();
    bending[hem] = edge_bending_deg(sim.mesh());
  }
  std::printf("edge bending: %.2f deg without hems, %.2f with\n", bending[0], bending[1]);
  EXPECT_LT(bending[1], 0.8 * bending[0]);
}

// The cloth bends as stiffly as its bending length says, whatever the node spacing: Peirce's
// cantilever test run on the simulation gives back the bending length asked for (Bullet's own
// bending links did not: their stiffness came from the spacing, 1.2 cm at 8 mm to 3 cm at 2 cm).
TEST(ClothSim, CantileverGivesBackTheBendingLength) {
  for (double spacing : {0.008, 0.016})
    for (double length : {0.02, 0.03, 0.04}) {
      TowelSpec towel;
      towel.width_m = 0.4;
      towel.length_m = 0.6;
      towel.resolution = static_cast<int>(std::lround(towel.length_m / spacing)) + 1;
      towel.bending_length_m = length;
      const double measured = ClothSim::cantilever_bending_length(towel, 2.5 * length);
      std::printf("spacing %.3f m: bending length %.3f m asked, %.4f measured\n", spacing, length, measured);
      EXPECT_NEAR(measured, length, 0.15 * length) << "spacing " << spacing;
    }
}

TEST(SpreadGarment, TheClothSimulationLaysTheGarmentAsSpreadByHandAndTheSameSeedGivesTheSameImage) {
  SpreadGarmentCamera camera;
  std::mt19937_64 a(5), b(5), flat_rng(5);
  const auto laid = render_spread_garment("towel", camera, a);
  const auto again = render_spread_garment("towel", camera, b);
  ASSERT_TRUE(laid.is_ok() && again.is_ok()) << laid.message();
  EXPECT_EQ(cv::norm(laid->bgr, again->bgr, cv::NORM_INF), 0) << "deterministic";
  SpreadGarmentCamera drawn = camera;
  drawn.cloth_simulation = false;
  const auto flat = render_spread_garment("towel", drawn, flat_rng);
  ASSERT_TRUE(flat.is_ok());
  // The same towel, drawn flat or laid as cloth: its corners moved by the hand's squeeze (the
  // rim pushed 4 to 8 % in), not by more than a tenth of its size, and all in view.
  const double side = cv::norm(flat->truth.landmarks[0] - flat->truth.landmarks[1]);
  double moved = 0;
  for (size_t k = 0; k < 4; ++k) {
    const cv::Point2d p = laid->truth.landmarks[k];
    moved = std::max(moved, cv::norm(p - flat->truth.landmarks[k]));
    EXPECT_TRUE(p.x > 0 && p.y > 0 && p.x < camera.size.width && p.y < camera.size.height);
  }
  EXPECT_GT(moved, 1.0) << "laid as cloth, not drawn";
  EXPECT_LT(moved, 0.1 * side);
  // Its outline is still a towel's: the corners' inner angles within a few degrees of right.
  for (size_t k = 0; k < 4; ++k) {
    const auto& l = laid->truth.landmarks;
    const double angle = graspflow::garment::inner_angle(l[(k + 3) % 4], l[k], l[(k + 1) % 4]);
    EXPECT_NEAR(angle, CV_PI / 2, 0.1) << k;
  }
}

}  // namespace
}  // namespace graspflow::sim
