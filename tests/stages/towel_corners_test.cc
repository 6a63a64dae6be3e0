// graphs/towel_corners.yaml end to end: on the rendered flat towel, whose corners are known
// exactly (every stage of source 000, section III, in the pipeline of section IV), and as
// shipped, on the simulated cloth towel.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>

#include "engine/registry.h"
#include "engine/scheduler.h"
#include "stages/paper_scale.h"
#include "stages/payload/corners.h"
#include "stages/payload/truth.h"
#include "tests/engine/test_stages.h"

namespace graspflow::vision {
namespace {

using testing::PacketLog;

/// The shipped graph with test.keep sinks on the outputs a test looks at; with `flat`, on
/// capture.flat_towel instead of the simulated cloth.
Graph towel_graph(bool flat) {
  Diagnostics diags;
  GraphFile file = read_graph_file(std::string(GRASPFLOW_SOURCE_DIR) + "/graphs/towel_corners.yaml", diags);
  if (flat)
    for (StageSpec& s : file.stages)
      if (s.name == "capture") {
        s.type.text = "capture.flat_towel";
        s.params.clear();
        s.set_param("views", Written{"16", {}});
      }
  for (StageSpec& s : file.stages)
    if (s.name == "corners") s.set_param("debug_dir", Written{"", {}});  // no pictures from the tests
  for (const auto& [name, from] : {std::pair{"keep_truth", "capture.truth"}, std::pair{"keep_2d", "corners.corners"},
                                   std::pair{"keep_3d", "localize.corners"}, std::pair{"keep_grasps", "grasp.grasps"}}) {
    StageSpec keep;
    keep.name = name;
    keep.type.text = "test.keep";
    keep.set_param("log", Written{name, {}});
    InputSpec in;
    in.port = "in";
    const std::string f = from;
    in.from_stage = f.substr(0, f.find('.'));
    in.from_port = f.substr(f.find('.') + 1);
    keep.inputs.push_back(in);
    file.stages.push_back(keep);
  }
  auto graph = build_graph(file, StageRegistry::global(), diags);
  EXPECT_TRUE(graph) << diags.str();
  return *graph;
}

TEST(TowelCorners, FindsTheFlatTowelsCornersIn2DAnd3DAndPlansGraspsAtThem) {
  PacketLog::get().clear();
  const Graph graph = towel_graph(true);
  Scheduler scheduler(graph, {});
  RunResult result = scheduler.run();
  ASSERT_TRUE(result.status.is_ok()) << result.status.message();
  ASSERT_EQ(result.stats.frames_completed, 16u);

  std::map<uint64_t, TowelTruth> truth;
  for (const Packet& p : PacketLog::get().packets("keep_truth")) truth[p.seq()] = p.get<TowelTruth>();
  const double match_px = paper_pixels(150, cv::Size(1632, 1224));  // section V's 150 px at 3312x4416

  // 2-D: once the border score has built up, every frame has corners, each on a true corner.
  const auto found_2d = PacketLog::get().packets("keep_2d");
  EXPECT_GE(found_2d.size(), 12u);
  int close = 0, detections = 0;
  for (const Packet& p : found_2d) {
    for (const Corner2D& c : p.get<Corners2D>()) {
      double nearest = 1e9;
      for (const auto& t : truth.at(p.seq()).corners_left) nearest = std::min(nearest, cv::norm(c.tip - t));
      ++detections;
      EXPECT_LT(nearest, match_px) << "frame " << p.seq() << ": a corner " << nearest << " px from any true one";
      close += nearest < 5;
    }
  }
  EXPECT_GE(close, detections * 9 / 10) << "tips within 5 px of the truth";

  // 3-D: accepted corners lie within 1.5 cm of the true corner.
  int accepted = 0;
  std::map<uint64_t, Corners3D> corners_3d;
  for (const Packet& p : PacketLog::get().packets("keep_3d")) {
    corners_3d[p.seq()] = p.get<Corners3D>();
    for (const Corner3D& c : p.get<Corners3D>()) {
      if (!c.accepted) continue;
      ++accepted;
      double nearest = 1e9;
      for (const auto& t : truth.at(p.seq()).corners_3d) nearest = std::min(nearest, cv::norm(c.tip - t));
      EXPECT_LT(nearest, 0.015) << "frame " << p.seq();
      EXPECT_NEAR(cv::norm(c.normal), 1.0, 1e-9);
    }
  }
  EXPECT_GE(accepted, 10);

  // Grasps: 5 cm from a tip along the bisector, approaching against the normal.
  int grasps = 0;
  for (const Packet& p : PacketLog::get().packets("keep_grasps")) {
    for (const GraspCandidate& g : p.get<GraspCandidates>()) {
      ++grasps;
      const Corner3D& corner = corners_3d.at(p.seq()).at(static_cast<size_t>(g.corner));
      EXPECT_TRUE(corner.accepted);
      EXPECT_NEAR(cv::norm(g.position - corner.tip), 0.05, 1e-9);
      EXPECT_NEAR((g.position - corner.tip).dot(corner.normal), 0.0, 1e-9) << "in the corner's plane";
      EXPECT_NEAR(cv::norm(g.approach), 1.0, 1e-9);
      EXPECT_NEAR(g.approach.dot(g.closing), 0.0, 1e-9);
      EXPECT_GT(g.approach[2], 0.0) << "moves from the camera's side towards the cloth";
    }
  }
  EXPECT_GE(grasps, 10);
}

TEST(TowelCorners, AsShippedOnTheSimulatedClothMostDetectionsAreVisibleCorners) {
  PacketLog::get().clear();
  const Graph graph = towel_graph(false);
  Scheduler scheduler(graph, {});
  RunResult result = scheduler.run();
  ASSERT_TRUE(result.status.is_ok()) << result.status.message();
  ASSERT_EQ(result.stats.frames_completed, 16u);
  std::map<uint64_t, TowelTruth> truth;
  for (const Packet& p : PacketLog::get().packets("keep_truth")) truth[p.seq()] = p.get<TowelTruth>();
  const double match_px = paper_pixels(150, cv::Size(1632, 1224));
  int detections = 0, on_visible = 0;
  for (const Packet& p : PacketLog::get().packets("keep_2d"))
    for (const Corner2D& c : p.get<Corners2D>()) {
      ++detections;
      const TowelTruth& t = truth.at(p.seq());
      for (size_t k = 0; k < t.corners_left.size(); ++k)
        if (t.visible[k] && cv::norm(c.tip - t.corners_left[k]) <= match_px) {
          ++on_visible;
          break;
        }
    }
  EXPECT_GE(detections, 4) << "the default towel shows corners in several views";
  EXPECT_GE(on_visible * 3, detections * 2) << on_visible << " of " << detections << " detections on a visible corner";
}

// The other graphs that run the detector (towel_grasp on the same scene, replay_corners on
// recorded images) say they run the one in towel_corners.yaml, tuned in docs/evaluation.md:
// they do, parameter for parameter, so that a retuning cannot leave one behind.
TEST(TowelCorners, EveryGraphWithTheDetectorRunsItsSettings) {
  const auto detector = [](const std::string& path) {
    Diagnostics diags;
    const GraphFile file = read_graph_file(path, diags);
    EXPECT_TRUE(diags.empty()) << diags.str();
    std::map<std::string, std::map<std::string, std::string>> settings;  // type -> param -> text
    for (const StageSpec& s : file.stages)
      if (s.type.text.rfind("flow.", 0) == 0 || s.type.text == "border.score" || s.type.text == "corners.ransac") {
        settings[s.type.text];
        for (const WrittenSetting& p : s.params)
          // grip_radius_px needs the gripper's position, which a recording lacks; pictures are no setting
          if (p.name != "grip_radius_px" && p.name != "debug_dir")
            settings[s.type.text][p.name] = p.value.text;
      }
    return settings;
  };
  const std::string dir = std::string(GRASPFLOW_SOURCE_DIR) + "/graphs/";
  const auto reference = detector(dir + "towel_corners.yaml");
  ASSERT_EQ(reference.size(), 3u) << "flow, border and corners";
  int others = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".yaml" || entry.path().filename() == "towel_corners.yaml") continue;
    auto settings = detector(entry.path().string());
    if (!settings.count("border.score")) continue;
    ++others;
    auto expected = reference;
    if (settings.count("flow.truth")) {  // the ablation: the true flow for DIS, all else the same
      EXPECT_TRUE(settings["flow.truth"].empty());
      settings.erase("flow.truth");
      expected.erase("flow.dis");
    }
    EXPECT_EQ(settings, expected) << entry.path().filename();
  }
  EXPECT_GE(others, 3) << "towel_grasp.yaml, replay_corners.yaml and towel_corners_flow_truth.yaml";
}

}  // namespace
}  // namespace graspflow::vision
