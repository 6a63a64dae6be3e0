// The robot cell's physics on small towels: which nodes a closing gripper takes, and what a
// grasp, a lift, a release and a pull apart do to the cloth, judged by the cell's truth.
#include "world/cell.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <set>
#include <tuple>

#include "engine/graph_file.h"

namespace graspflow::world {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A towel dropped flat onto the pile table, no cameras: the tests want the physics only.
CellSpec flat_towel(uint64_t seed) {
  CellSpec s = CellSpec::standard();
  s.seed = seed;
  s.towel.resolution = 20;
  s.crumple = 0;
  s.cameras.clear();
  s.start_settle_s = 1.5;
  return s;
}

cv::Vec3d centroid(const sim::ClothMesh& m) {
  cv::Vec3d sum(0, 0, 0);
  for (const cv::Vec3d& p : m.positions) sum += p;
  return sum / static_cast<double>(m.positions.size());
}

double lowest(const sim::ClothMesh& m) {
  double z = 1e9;
  for (const cv::Vec3d& p : m.positions) z = std::min(z, p[2]);
  return z;
}

// No node in the air above the table, none in it, and the middle of the cloth over it (a towel
// may hang over an edge).
::testing::AssertionResult lies_on(const TableSpec& table, const sim::ClothMesh& m) {
  const double top = table.centre[2];
  for (const cv::Vec3d& p : m.positions) {
    if (p[2] > top + 0.06) return ::testing::AssertionFailure() << "a node " << p[2] - top << " m above the table";
    const bool over = std::abs(p[0] - table.centre[0]) < table.size[0] / 2 - 0.02 &&
                      std::abs(p[1] - table.centre[1]) < table.size[1] / 2 - 0.02;
    if (over && p[2] < top - 0.005) return ::testing::AssertionFailure() << "a node " << top - p[2] << " m into the table";
  }
  const cv::Vec3d c = centroid(m);
  if (std::abs(c[0] - table.centre[0]) > table.size[0] / 2 || std::abs(c[1] - table.centre[1]) > table.size[1] / 2)
    return ::testing::AssertionFailure() << "its middle is off the table";
  return ::testing::AssertionSuccess();
}

// Fingers down, the jaws closing along `closing` (horizontal).
ToolPose down_at(const cv::Vec3d& p, const cv::Vec3d& closing) {
  const cv::Vec3d z(0, 0, -1), y = cv::normalize(closing), x = y.cross(z);
  const cv::Matx33d r(x[0], y[0], z[0], x[1], y[1], z[1], x[2], y[2], z[2]);
  return {p, sim::rpy_of(r)};
}

// Drives grippers as their drivers would: each tool moves at `speed` m/s to its goal, all at
// once, the cell stepping; then on until the cell's tools are there (they follow at its limit).
struct Drive {
  int gripper;
  ToolPose& tool;
  cv::Vec3d to;
  double opening = 0;
};
void move_all(Cell& cell, std::initializer_list<Drive> drives, double speed = 0.3) {
  const double dt = cell.spec().physics.time_step_s;
  for (bool moving = true; moving;) {
    moving = false;
    for (const Drive& d : drives) {
      const cv::Vec3d to_go = d.to - d.tool.position;
      const double n = cv::norm(to_go), reach = speed * dt;
      d.tool.position = n <= reach ? d.to : d.tool.position + to_go * (reach / n);
      moving |= n > reach;
      cell.set_tool(d.gripper, d.tool, d.opening);
    }
    cell.step();
  }
  for (int i = 0; i < 2000; ++i) {
    bool there = true;
    for (const Drive& d : drives)
      there &= cv::norm(cell.truth().grippers[static_cast<size_t>(d.gripper)].tool.position - d.to) < 1e-6;
    if (there) break;
    cell.step();
  }
}
void move(Cell& cell, int g, ToolPose& tool, double opening, const cv::Vec3d& to, double speed = 0.3) {
  move_all(cell, {{g, tool, to, opening}}, speed);
}

void jaws(Cell& cell, int g, const ToolPose& tool, double opening) {
  cell.set_tool(g, tool, opening);
  for (int i = 0; i < 24; ++i) cell.step();
}

// Where a grasp `inset_m` in from corner k goes: along the diagonal towards the middle, at the
// cloth's height, the tool point 1 cm below it (the fingertips under the cloth).
cv::Vec3d grasp_point(const Cell& cell, int k, double inset_m) {
  const sim::ClothMesh m = cell.truth().towels[0].mesh;
  const cv::Vec3d tip = m.positions[static_cast<size_t>(m.corner_nodes[static_cast<size_t>(k)])];
  cv::Vec3d in = centroid(m) - tip;
  in[2] = 0;
  cv::Vec3d p = tip + cv::normalize(in) * inset_m;
  p[2] = tip[2] - 0.01;
  return p;
}

TEST(Cell, RpyOfGivesTheRotationBack) {
  const ToolPose t{{0, 0, 0}, {0.3, -0.7, 2.1}};
  const cv::Vec3d back = sim::rpy_of(t.rotation());
  EXPECT_NEAR(back[0], 0.3, 1e-9);
  EXPECT_NEAR(back[1], -0.7, 1e-9);
  EXPECT_NEAR(back[2], 2.1, 1e-9);
}

TEST(Cell, TheFingerBoxIsBetweenThePadsBackFromTheTips) {
  const FingerSpec f;
  const Box box = grasp_box(f, 0.06);
  EXPECT_TRUE(box.contains({0, 0, -0.02}));
  EXPECT_TRUE(box.contains({0.009, 0.029, -0.049}));
  EXPECT_FALSE(box.contains({0, 0.031, -0.02})) << "outside the opening";
  EXPECT_FALSE(box.contains({0.011, 0, -0.02})) << "beside the pads";
  EXPECT_FALSE(box.contains({0, 0, 0.01})) << "beyond the tips";
  EXPECT_FALSE(box.contains({0, 0, -0.06})) << "behind the pads, at the palm";
}

TEST(Cell, TheNodesBetweenTheJawsAreThoseInTheBoxWhereverTheToolPoints) {
  Cell cell(flat_towel(3));
  const CellTruth truth = cell.truth();
  const sim::ClothMesh& m = truth.towels[0].mesh;
  const GripperSpec gripper;
  // A tool with its fingers down and a tool lying sideways: the same rule in the tool frame.
  for (const ToolPose& tool : {down_at(centroid(m) + cv::Vec3d(0, 0, 0.02), {0, 1, 0}),
                               ToolPose{centroid(m) + cv::Vec3d(0.01, 0, 0), {0.4, kPi / 2, 0.2}}}) {
    const std::vector<NodeRef> between = cell.nodes_between_jaws(gripper, tool, 0.085);
    size_t expected = 0;
    Box box = grasp_box(gripper.fingers, 0.085);
    const double half = sim::node_spacing(cell.spec().towel) / 2;
    box.half[0] += half;
    box.half[2] += half;
    for (size_t i = 0; i < m.positions.size(); ++i) {
      const bool in = box.contains(tool.local(m.positions[i]));
      expected += in;
      EXPECT_EQ(in, std::find(between.begin(), between.end(), NodeRef{0, static_cast<int>(i)}) != between.end())
          << "node " << i;
    }
    EXPECT_EQ(between.size(), expected);
  }
}

TEST(Cell, ATowelDroppedOnThePileTableLiesOnIt) {
  Cell cell(flat_towel(5));
  const sim::ClothMesh m = cell.truth().towels[0].mesh;
  EXPECT_TRUE(lies_on(cell.spec().pile, m));
  EXPECT_NEAR(centroid(m)[0], cell.spec().pile.centre[0], 0.15);
  EXPECT_NEAR(centroid(m)[1], cell.spec().pile.centre[1], 0.15);
}

TEST(Cell, AGraspAtACornerHoldsTheTowelByThatCornerAndLiftsIt) {
  Cell cell(flat_towel(7));
  const int k = 2;
  const cv::Vec3d at = grasp_point(cell, k, 0.05);
  ToolPose tool = down_at(at + cv::Vec3d(0, 0, 0.15), {1, 0, 0});
  cell.set_tool(1, tool, 0.085);
  move(cell, 1, tool, 0.085, at);
  jaws(cell, 1, tool, 0.0);
  const CellTruth held = cell.truth();
  ASSERT_FALSE(held.grippers[1].held.empty()) << "closed on the cloth, holding nothing";
  const sim::TowelSpec& t = cell.spec().towel;
  const cv::Vec2d corner = sim::corner_uv(t, k);
  for (const NodeRef& n : held.grippers[1].held)
    EXPECT_LT(cv::norm(cell.physics().uv(0, n.node) - corner), 0.11) << "a node far from the corner was taken";
  move(cell, 1, tool, 0.0, at + cv::Vec3d(0, 0, 0.85));
  cell.settle(0.2, 3);
  const sim::ClothMesh m = cell.truth().towels[0].mesh;
  EXPECT_GT(lowest(m), cell.spec().pile.centre[2] + 0.05) << "the towel did not leave the table";
  // Hanging by that corner, the corner's end is the top of the towel.
  const cv::Vec3d tip = m.positions[static_cast<size_t>(m.corner_nodes[k])];
  for (const cv::Vec3d& p : m.positions) EXPECT_LT(p[2], tip[2] + 0.06);
}

TEST(Cell, AGraspBesideTheClothHoldsNothing) {
  Cell cell(flat_towel(7));
  const sim::ClothMesh m = cell.truth().towels[0].mesh;
  // 3 cm outside the towel's outline: from corner 0 away from the middle, the jaws along the
  // edge from corner 0 to corner 1.
  const cv::Vec3d tip0 = m.positions[static_cast<size_t>(m.corner_nodes[0])];
  const cv::Vec3d tip1 = m.positions[static_cast<size_t>(m.corner_nodes[1])];
  const cv::Vec3d tip3 = m.positions[static_cast<size_t>(m.corner_nodes[3])];
  cv::Vec3d along = tip1 - tip0, out = tip0 - tip3;
  along[2] = out[2] = 0;
  cv::Vec3d at = (tip0 + tip1) / 2 + cv::normalize(out) * 0.03;
  at[2] = tip0[2] - 0.01;
  ToolPose tool = down_at(at + cv::Vec3d(0, 0, 0.15), along);
  cell.set_tool(1, tool, 0.085);
  move(cell, 1, tool, 0.085, at);
  jaws(cell, 1, tool, 0.0);
  EXPECT_TRUE(cell.truth().grippers[1].closed);
  EXPECT_TRUE(cell.truth().grippers[1].held.empty()) << cell.truth().grippers[1].held.size() << " nodes";
  move(cell, 1, tool, 0.0, at + cv::Vec3d(0, 0, 0.4));
  EXPECT_LT(lowest(cell.truth().towels[0].mesh), cell.spec().pile.centre[2] + 0.02) << "the towel came up";
}

TEST(Cell, OpeningTheJawsDropsTheClothOntoTheTable) {
  Cell cell(flat_towel(9));
  const cv::Vec3d at = grasp_point(cell, 0, 0.05);
  ToolPose tool = down_at(at + cv::Vec3d(0, 0, 0.1), {0, 1, 0});
  move(cell, 1, tool, 0.085, at);
  jaws(cell, 1, tool, 0.0);
  move(cell, 1, tool, 0.0, at + cv::Vec3d(0, 0, 0.3));
  ASSERT_FALSE(cell.truth().grippers[1].held.empty());
  jaws(cell, 1, tool, 0.085);
  EXPECT_TRUE(cell.truth().grippers[1].held.empty());
  for (int i = 0; i < cell.physics().nodes(0); ++i) EXPECT_FALSE(cell.physics().held(0, i));
  cell.settle(0.05, 4);
  EXPECT_TRUE(lies_on(cell.spec().pile, cell.truth().towels[0].mesh));
}

// Two grippers hold one edge's ends and pull apart: the cloth goes taut at its size and no
// further (source 000's pull-taut), sliding in the grips; pulled much further it slips out.
TEST(Cell, PullingTwoHeldCornersApartStopsAtTheTowelsSize) {
  Cell cell(flat_towel(11));
  const cv::Vec3d a = grasp_point(cell, 0, 0.04), b = grasp_point(cell, 1, 0.04);
  cv::Vec3d along = b - a;
  along[2] = 0;
  ToolPose left = down_at(a + cv::Vec3d(0, 0, 0.1), along), right = down_at(b + cv::Vec3d(0, 0, 0.1), along);
  move_all(cell, {{0, left, a, 0.085}, {1, right, b, 0.085}});
  jaws(cell, 0, left, 0.0);
  jaws(cell, 1, right, 0.0);
  ASSERT_FALSE(cell.truth().grippers[0].held.empty());
  ASSERT_FALSE(cell.truth().grippers[1].held.empty());
  move_all(cell, {{0, left, a + cv::Vec3d(0, 0, 0.4)}, {1, right, b + cv::Vec3d(0, 0, 0.4)}});
  // Apart along the edge, to 3 cm beyond the held places' distance on the flat towel.
  const CellTruth grasped = cell.truth();
  const auto flat_place = [&](int g) {
    cv::Vec2d sum(0, 0);
    for (const NodeRef& n : grasped.grippers[static_cast<size_t>(g)].held) sum += cell.physics().uv(0, n.node);
    return sum / static_cast<double>(grasped.grippers[static_cast<size_t>(g)].held.size());
  };
  const double flat = cv::norm(flat_place(0) - flat_place(1)), width = cell.spec().towel.width_m;
  const cv::Vec3d dir = cv::normalize(along), mid = (left.position + right.position) / 2;
  move_all(cell, {{0, left, mid - dir * (flat / 2 + 0.015)}, {1, right, mid + dir * (flat / 2 + 0.015)}}, 0.1);
  cell.settle(0.1, 2);
  const CellTruth taut = cell.truth();
  const sim::ClothMesh& m = taut.towels[0].mesh;
  const double tips = cv::norm(m.positions[static_cast<size_t>(m.corner_nodes[0])] - m.positions[static_cast<size_t>(m.corner_nodes[1])]);
  EXPECT_NEAR(tips, width, 0.02) << "the held edge's corners";
  EXPECT_FALSE(taut.grippers[0].held.empty()) << "lost in the pull";
  EXPECT_FALSE(taut.grippers[1].held.empty());
  // Much further: the cloth slides out of the grips rather than stretch.
  move_all(cell, {{0, left, mid - dir * (flat / 2 + 0.25)}, {1, right, mid + dir * (flat / 2 + 0.25)}}, 0.1);
  const CellTruth pulled = cell.truth();
  const sim::ClothMesh& p = pulled.towels[0].mesh;
  EXPECT_LT(cv::norm(p.positions[static_cast<size_t>(p.corner_nodes[0])] - p.positions[static_cast<size_t>(p.corner_nodes[1])]),
            width + 0.03);
  EXPECT_TRUE(pulled.grippers[0].held.empty() || pulled.grippers[1].held.empty()) << "held on, 50 cm beyond the towel";
}

TEST(Cell, TheHangingSceneStartsHeldByTheRightGripper) {
  CellSpec s = flat_towel(13);
  s.scene = SceneKind::Hanging;
  Cell cell(s);
  const CellTruth t = cell.truth();
  EXPECT_TRUE(t.grippers[1].closed);
  EXPECT_FALSE(t.grippers[1].held.empty());
  EXPECT_TRUE(t.grippers[0].held.empty());
  EXPECT_GT(lowest(t.towels[0].mesh), cell.spec().pile.centre[2]) << "hanging, not lying";
}

TEST(Cell, TheSameSeedGivesTheSameWorld) {
  CellSpec s = flat_towel(17);
  s.crumple = 0.6;
  Cell a(s), b(s);
  EXPECT_EQ(a.truth().towels[0].mesh.positions, b.truth().towels[0].mesh.positions);
  s.seed = 18;
  Cell c(s);
  EXPECT_NE(a.truth().towels[0].mesh.positions, c.truth().towels[0].mesh.positions);
}

TEST(Cell, TheStereoPairSeesTheHangingTowelAgainstTheBackground) {
  CellSpec s = flat_towel(19);
  s.scene = SceneKind::Hanging;
  s.cameras = CellSpec::standard().cameras;
  for (auto& c : s.cameras) c.size = {408, 306}, c.focal_px /= 4;
  Cell cell(s);
  const int stereo = cell.camera_index("stereo");
  ASSERT_GE(stereo, 0);
  const CameraImages seen = cell.render(stereo, 1);
  ASSERT_FALSE(seen.right.empty());
  // Green at the top corners; the towel (not green) below the grip, in the upper middle, where
  // capture.synthetic_towel's rig sees it (the grip 0.45 m above the cameras, 1.3 m ahead).
  const auto green = [](const cv::Vec3b& p) { return p[1] > p[2] + 60 && p[1] > p[0] + 60; };
  EXPECT_TRUE(green(seen.left.at<cv::Vec3b>(5, 5)));
  EXPECT_TRUE(green(seen.left.at<cv::Vec3b>(5, seen.left.cols - 5)));
  int towel = 0, window = 0;
  for (int y = seen.left.rows / 8; y < seen.left.rows / 2; ++y)
    for (int x = seen.left.cols * 2 / 5; x < seen.left.cols * 3 / 5; ++x, ++window) towel += !green(seen.left.at<cv::Vec3b>(y, x));
  EXPECT_GT(towel, window / 5) << "little towel below the grip";
  EXPECT_GT(cv::norm(seen.left, seen.right, cv::NORM_L1), 0) << "both eyes see the same";
}

}  // namespace
}  // namespace graspflow::world

namespace graspflow::world {
namespace {

// The RGB-D sensor's depth: right on average, in layers that coarsen with the square of the
// depth, and 0 where nothing is seen or the range ends.
TEST(SensorDepth, IsQuantisedInDisparityAndNoisierFarAway) {
  CameraSpec kinect;
  kinect.depth = true;
  kinect.focal_px = 525;
  const auto measure = [&](float z) {
    const cv::Mat seen = sensor_depth(cv::Mat(200, 200, CV_32F, cv::Scalar(z)), kinect, 3);
    cv::Mat metres;
    seen.convertTo(metres, CV_64F, 1e-3);
    cv::Scalar mean, sd;
    cv::meanStdDev(metres, mean, sd);
    std::set<uint16_t> layers(seen.begin<uint16_t>(), seen.end<uint16_t>());
    return std::tuple{mean[0], sd[0], layers.size()};
  };
  const auto [near_mean, near_sd, near_layers] = measure(1.0f);
  const auto [far_mean, far_sd, far_layers] = measure(3.0f);
  EXPECT_NEAR(near_mean, 1.0, 0.003);
  EXPECT_NEAR(far_mean, 3.0, 0.03);
  EXPECT_GT(far_sd, 5 * near_sd) << "the error grows with the square of the depth";
  EXPECT_LE(far_layers, 6u) << "3 m comes back in a few layers about 29 mm apart";
  const cv::Mat edge = sensor_depth(cv::Mat(10, 10, CV_32F, cv::Scalar(0)), kinect, 1);
  EXPECT_EQ(cv::countNonZero(edge), 0) << "nothing seen is 0";
  const cv::Mat beyond = sensor_depth(cv::Mat(10, 10, CV_32F, cv::Scalar(5.0f)), kinect, 1);
  EXPECT_EQ(cv::countNonZero(beyond), 0) << "beyond the range is 0";
}

// The projector's shadow: a box 1 m away before a wall 2 m away leaves a hole on the wall left
// of the box (the projector is to the camera's right), f b (1/1 - 1/2) = 525 x 0.075 / 2 =
// 19.7 px wide; the wall right of the box and the box itself are seen.
TEST(SensorDepth, ANearEdgeShadowsTheFarSurfaceOnTheProjectorsOtherSide) {
  CameraSpec kinect;
  kinect.depth = true;
  kinect.focal_px = 525;
  cv::Mat truth(40, 200, CV_32F, cv::Scalar(2.0f));
  truth(cv::Rect(100, 0, 40, 40)).setTo(1.0f);
  const cv::Mat seen = sensor_depth(truth, kinect, 5);
  const int row = 20;
  int hole = 0;
  for (int x = 99; x >= 0 && seen.at<uint16_t>(row, x) == 0; --x) ++hole;
  EXPECT_NEAR(hole, 19, 1) << "the shadow left of the box";
  EXPECT_EQ(cv::countNonZero(seen(cv::Rect(0, row, 75, 1))), 75) << "the wall farther left is seen";
  EXPECT_EQ(cv::countNonZero(seen(cv::Rect(100, row, 40, 1))), 40) << "the box is seen";
  EXPECT_EQ(cv::countNonZero(seen(cv::Rect(140, row, 60, 1))), 60) << "no shadow right of the box";
}

TEST(Cell, TheRgbdCameraSeesThePileTableAtItsDistance) {
  CellSpec s = flat_towel(21);
  s.cameras = CellSpec::standard().cameras;
  Cell cell(s);
  const int rgbd = cell.camera_index("rgbd");
  ASSERT_GE(rgbd, 0);
  const CameraImages seen = cell.render(rgbd, 1);
  ASSERT_EQ(seen.depth.type(), CV_16U);
  ASSERT_EQ(seen.depth.size(), seen.left.size());
  // Its optical axis meets the table's top 1.08 m away (a towel lies there, a little nearer).
  const double centre_m = seen.depth.at<uint16_t>(seen.depth.rows / 2, seen.depth.cols / 2) / 1000.0;
  EXPECT_GT(centre_m, 1.0);
  EXPECT_LT(centre_m, 1.095);
  EXPECT_EQ(seen.depth.at<uint16_t>(2, seen.depth.cols - 3), 0) << "the background is nothing, so no depth";
}

// The graphs that watch the cell carry its calibration as parameters: graphs/cell_lowest_point.yaml's
// capture and filter name the hanging_rgbd camera's pose, and its `down` (the robot's vertical,
// in the camera's optical frame) is that pose's, so the cone hangs straight down from the grip.
TEST(CellGraphs, TheLowestPointGraphHasTheHangingCamerasCalibration) {
  const CellSpec cell = CellSpec::standard();
  const CameraSpec* cam = cell.camera("hanging_rgbd");
  ASSERT_NE(cam, nullptr);
  ASSERT_TRUE(cam->depth);
  Diagnostics diags;
  const GraphFile file = read_graph_file(std::string(GRASPFLOW_SOURCE_DIR) + "/graphs/cell_lowest_point.yaml", diags);
  ASSERT_TRUE(diags.empty()) << diags.str();
  const auto param = [&](const std::string& stage, const std::string& name) -> std::optional<std::string> {
    for (const StageSpec& s : file.stages)
      if (s.name == stage)
        for (const WrittenSetting& w : s.params)
          if (w.name == name) return w.value.text;
    return std::nullopt;
  };
  const auto number = [&](const std::string& stage, const std::string& name) {
    const auto text = param(stage, name);
    return text ? std::stod(*text) : 0.0;  // an angle not written is the stage's default, 0
  };
  for (const char* stage : {"capture", "filter"}) {
    EXPECT_DOUBLE_EQ(number(stage, "camera_x_m"), cam->position[0]) << stage;
    EXPECT_DOUBLE_EQ(number(stage, "camera_y_m"), cam->position[1]) << stage;
    EXPECT_DOUBLE_EQ(number(stage, "camera_z_m"), cam->position[2]) << stage;
    EXPECT_DOUBLE_EQ(number(stage, "camera_roll_deg"), cam->roll_deg) << stage;
    EXPECT_DOUBLE_EQ(number(stage, "camera_pitch_deg"), cam->pitch_deg) << stage;
    EXPECT_DOUBLE_EQ(number(stage, "camera_yaw_deg"), cam->yaw_deg) << stage;
  }
  // The cell's down, (0, 0, -1), in the optical frame: its dot with each optical axis.
  const cv::Vec3d origin = optical_to_cell(*cam, {0, 0, 0});
  cv::Vec3d down;
  for (int axis = 0; axis < 3; ++axis) {
    cv::Vec3d e(0, 0, 0);
    e[axis] = 1;
    down[axis] = (optical_to_cell(*cam, e) - origin).dot(cv::Vec3d(0, 0, -1));
  }
  for (const char* stage : {"segment", "lowest"}) {
    const auto text = param(stage, "down");
    ASSERT_TRUE(text) << stage << " has no down";
    double x = 0, y = 0, z = 0;
    ASSERT_EQ(std::sscanf(text->c_str(), "%lf,%lf,%lf", &x, &y, &z), 3) << *text;
    EXPECT_NEAR(cv::norm(cv::Vec3d(x, y, z) - down), 0, 1e-5) << stage << ": " << *text << ", the camera's down is " << down;
  }
  EXPECT_EQ(param("capture", "color_channel"), "WORLD_HANGING_RGBD_COLOR");
  EXPECT_EQ(param("capture", "depth_channel"), "WORLD_HANGING_RGBD_DEPTH");
}

}  // namespace
}  // namespace graspflow::world
