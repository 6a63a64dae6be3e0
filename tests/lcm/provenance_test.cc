// A frame followed across processes (issue 20, item 3): a camera graph and a perception graph,
// real processes on LCM over loopback; each message carries the frame's record, the second
// graph continues the first's, and `graspflow trace` lays both traces on one clock, flagging
// clocks that disagree.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "bus/bus.h"
#include "graspflow_msgs/image_t.hpp"
#include "graspflow_msgs/pipeline_stats_t.hpp"
#include "tests/lcm/eventually.h"
#include "tests/lcm/processes.h"

namespace graspflow {
namespace {

using namespace std::chrono_literals;
using testing::eventually;
using testing::Latest;
using testing::Process;

class Provenance : public testing::ScratchTest {
 protected:
  Provenance() : ScratchTest("graspflow_provenance") {}
  std::string graph(const std::string& name) const { return std::string(GRASPFLOW_SOURCE_DIR) + "/graphs/" + name; }
  std::string at(const std::string& name) const { return (dir_ / name).string(); }
};

TEST_F(Provenance, AFrameKeepsItsRecordFromTheCameraProcessThroughThePerceptionProcess) {
  constexpr int kFrames = 3;
  // The perception side: the images back from the bus, segmented, and sent on again (what it
  // finds does not matter here: that the frame's record goes on does).
  const std::string perception_graph = at("perception.yaml");
  std::ofstream(perception_graph) << R"(
graph: perception
pipeline: { depth: 4, workers: 2, mode: offline, on_error: stop }
lcm: { stats_channel: TEST_PERCEPTION_STATS }
stages:
  capture: { type: capture.lcm, params: { channel: TEST_IMAGES, frames: 3, timeout_s: 120 } }
  segment: { type: segment.chroma_key, in: { image: capture.image } }
  publish: { type: publish.lcm, in: { in: capture.image }, params: { channel: TEST_AGAIN, encoding: jpeg } }
)";
  Latest<graspflow_msgs::image_t> again(*bus_, "TEST_AGAIN");
  Latest<graspflow_msgs::pipeline_stats_t> perception_up(*bus_, "TEST_PERCEPTION_STATS");
  Process perception({GRASPFLOW_BIN, "run", perception_graph, "--lcm-url", url_, "--quiet", "--trace",
                      at("perception.json")},
                     at("perception.log"));
  ASSERT_TRUE(eventually([&] { return perception_up.count() > 0; }, 60s)) << perception.log_text();
  Process camera({GRASPFLOW_BIN, "run", graph("camera.yaml"), "--lcm-url", url_, "--quiet", "--set",
                  "capture.views=" + std::to_string(kFrames), "--set", "capture.width=408", "--set",
                  "capture.height=306", "--set", "capture.resolution=20", "--set", "publish.channel=TEST_IMAGES",
                  "--trace", at("camera.json")},
                 at("camera.log"));
  ASSERT_EQ(camera.wait(120s), 0) << camera.log_text();
  ASSERT_EQ(perception.wait(120s), 0) << perception.log_text();
  ASSERT_TRUE(eventually([&] { return again.count() == kFrames; }, 5s)) << again.count() << " images sent on";

  int64_t seq = 0;
  for (const auto& m : again.all()) {
    const auto& p = m.header.provenance;
    SCOPED_TRACE("frame " + std::to_string(m.header.seq));
    EXPECT_EQ(m.header.seq, seq++) << "the camera's numbers, kept";
    EXPECT_EQ(p.origin, "graspflow/camera");
    // The camera's source, then the perception graph's source; its segmenter too when it had
    // ended before the publisher began (it runs beside it).
    ASSERT_GE(p.stages.size(), 2u);
    ASSERT_LE(p.stages.size(), 3u);
    ASSERT_EQ(p.num_stages, static_cast<int32_t>(p.stages.size()));
    EXPECT_EQ(p.stages[0].process + ":" + p.stages[0].stage, "graspflow/camera:capture");
    EXPECT_EQ(p.stages[1].process + ":" + p.stages[1].stage, "graspflow/perception:capture");
    if (p.stages.size() == 3) {
      EXPECT_EQ(p.stages[2].process + ":" + p.stages[2].stage, "graspflow/perception:segment");
    }
    for (const auto& c : p.stages) EXPECT_LE(c.start_utime, c.end_utime) << c.stage;
    EXPECT_LE(p.capture_utime, p.stages[0].end_utime) << "captured before the camera's source call ended";
    EXPECT_LT(p.stages[0].end_utime, p.stages[1].end_utime) << "made before it arrived";
    EXPECT_LE(p.stages.back().end_utime, m.header.utime) << "every call in it ended before the message went";
  }

  // One clock: the camera's frames hop to the perception process, each once, and no frame
  // arrives before it left.
  Process merge({GRASPFLOW_BIN, "trace", at("camera.json"), at("perception.json"), "--out", at("both.json")},
                at("merge.log"));
  ASSERT_EQ(merge.wait(60s), 0) << merge.log_text();
  EXPECT_NE(merge.log_text().find("hop graspflow/camera -> graspflow/perception: 3 frames"), std::string::npos)
      << merge.log_text();
  std::ifstream in(at("both.json"));
  const nlohmann::json both = nlohmann::json::parse(in);
  ASSERT_EQ(both["metadata"]["hops"].size(), 1u);
  EXPECT_GE(both["metadata"]["hops"][0]["gap_min_us"].get<double>(), 0);
  std::set<int> pids;
  int arrows = 0;
  for (const auto& e : both["traceEvents"]) {
    if (e["ph"] == "X") pids.insert(e["pid"].get<int>());
    if (e["ph"] == "s" || e["ph"] == "f") ++arrows;
  }
  EXPECT_EQ(pids, (std::set<int>{1, 2}));
  EXPECT_EQ(arrows, 2 * kFrames);

  // The same traces with the perception host's clock 10 s behind: the frames arrive before
  // they left, and the merge says so and fails.
  nlohmann::json skewed;
  {
    std::ifstream again(at("perception.json"));
    skewed = nlohmann::json::parse(again);
  }
  skewed["metadata"]["origin_utime"] = skewed["metadata"]["origin_utime"].get<int64_t>() - 10'000'000;
  std::ofstream(at("perception_skewed.json")) << skewed.dump();
  Process skewed_merge({GRASPFLOW_BIN, "trace", at("camera.json"), at("perception_skewed.json"), "--out",
                        at("skewed.json")},
                       at("skewed.log"));
  EXPECT_EQ(skewed_merge.wait(60s), 1) << skewed_merge.log_text();
  EXPECT_NE(skewed_merge.log_text().find("3 frames arrived before leaving: the clocks of these two processes disagree"),
            std::string::npos)
      << skewed_merge.log_text();

  // A file that is not a graspflow trace is named.
  std::ofstream(at("other.json")) << R"({"traceEvents": []})";
  Process bad({GRASPFLOW_BIN, "trace", at("camera.json"), at("other.json"), "--out", at("bad.json")}, at("bad.log"));
  EXPECT_EQ(bad.wait(60s), 2);
  EXPECT_NE(bad.log_text().find(at("other.json") + ": its metadata has no process and origin_utime"), std::string::npos)
      << bad.log_text();
}

}  // namespace
}  // namespace graspflow
