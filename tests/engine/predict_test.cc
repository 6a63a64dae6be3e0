// The throughput model (engine/predict.h) on graphs whose answer is known by hand: each
// figure here follows from the stage costs alone, so the model must reproduce it.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "engine/predict.h"
#include "tests/engine/run_graph.h"

namespace graspflow {
namespace {

using testing::graph_from_text;

// A profile as `graspflow run --stats-json` writes it: per stage calls, busy seconds and,
// where given, CPU seconds.
nlohmann::json profile_json(uint64_t frames, const std::vector<std::tuple<std::string, uint64_t, double, double>>& stages) {
  nlohmann::json j;
  j["graph"] = "g";
  j["depth"] = 1;
  j["workers"] = 1;
  j["frames_admitted"] = frames;
  for (const auto& [name, calls, busy, cpu] : stages) {
    j["stages"][name] = {{"frames", calls}, {"busy_seconds", busy}};
    if (cpu >= 0) j["stages"][name]["cpu_seconds"] = cpu;
  }
  return j;
}

Prediction predicted(const std::string& yaml, const nlohmann::json& profile, int depth, int workers, int cores,
                     int frames = 400) {
  auto g = graph_from_text(yaml);
  EXPECT_TRUE(g);
  auto p = profile_from_json(profile, "profile.json");
  EXPECT_TRUE(p) << p.message();
  auto r = predict(*g, *p, depth, workers, cores, frames);
  EXPECT_TRUE(r) << r.message();
  return r ? *r : Prediction{};
}

const char* kChain = R"(
stages:
  src: { type: debug.counter }
  a:   { type: debug.busy, in: { in: src.out } }
  b:   { type: debug.busy, in: { in: a.out } }
  c:   { type: debug.busy, in: { in: b.out } }
  d:   { type: debug.busy, in: { in: c.out } }
)";

// Four 2 ms stages, a source that costs nothing: 8 ms a frame of work.
nlohmann::json chain_profile(double cpu_share = 1) {
  std::vector<std::tuple<std::string, uint64_t, double, double>> s = {{"src", 100, 0.0, 0.0}};
  for (const char* n : {"a", "b", "c", "d"}) s.emplace_back(n, 100, 0.2, 0.2 * cpu_share);
  return profile_json(100, s);
}

TEST(Predict, OneWorkerDoesAFramesWorkAtATime) {
  const auto p = predicted(kChain, chain_profile(), 4, 1, 2);
  EXPECT_NEAR(p.frames_per_second, 125, 2);
  EXPECT_EQ(p.bottleneck, "workers");
}

TEST(Predict, DepthOneLeavesTheSecondWorkerIdleAndDepthTwoUsesIt) {
  const auto one = predicted(kChain, chain_profile(), 1, 2, 2);
  EXPECT_NEAR(one.frames_per_second, 125, 2);
  EXPECT_EQ(one.bottleneck, "depth") << "one frame in flight, its stages one after the other";
  EXPECT_NEAR(one.latency_ms, 8, 0.2);
  const auto two = predicted(kChain, chain_profile(), 2, 2, 2);
  EXPECT_NEAR(two.frames_per_second, 250, 4);
  EXPECT_EQ(two.bottleneck, "workers");
}

TEST(Predict, WorkersBeyondTheCoresShareThem) {
  const auto p = predicted(kChain, chain_profile(), 4, 2, 1);
  EXPECT_NEAR(p.frames_per_second, 125, 2) << "two workers on one core do one core's work";
  EXPECT_EQ(p.bottleneck, "cores");
  // Stages that sleep most of their time (a tenth on a core) do not need the core.
  const auto sleepy = predicted(kChain, chain_profile(0.1), 4, 2, 1);
  EXPECT_NEAR(sleepy.frames_per_second, 250, 12);
}

TEST(Predict, ASerialStageHoldsTheThroughputAtItsOwnRate) {
  const char* graph = R"(
stages:
  src:  { type: debug.counter }
  a:    { type: debug.busy, in: { in: src.out } }
  plan: { type: debug.busy, in: { in: a.out }, params: { serial: true } }
)";
  const auto profile = profile_json(100, {{"src", 100, 0.0, 0.0}, {"a", 100, 0.2, 0.2}, {"plan", 100, 0.5, 0.5}});
  const auto p = predicted(graph, profile, 8, 2, 2);
  EXPECT_NEAR(p.frames_per_second, 200, 4) << "5 ms serial: 200 frames/s, whatever the workers";
  EXPECT_EQ(p.bottleneck, "stage plan (serial)");
}

TEST(Predict, ASlowSourceHoldsItAndSkippedFramesCostNothing) {
  const char* graph = R"(
stages:
  src: { type: debug.counter }
  a:   { type: debug.busy, in: { in: src.out } }
)";
  // The source takes 10 ms a frame; `a` ran on half the frames, 4 ms each time.
  const auto profile = profile_json(100, {{"src", 100, 1.0, 1.0}, {"a", 50, 0.2, 0.2}});
  const auto p = predicted(graph, profile, 4, 2, 2);
  EXPECT_NEAR(p.frames_per_second, 100, 2);
  EXPECT_EQ(p.bottleneck, "source");
  const auto one = predicted(graph, profile, 1, 1, 1);
  EXPECT_NEAR(one.frames_per_second, 1000.0 / 12, 2) << "one core: the source's 10 ms and a's 2 ms on average";
}

TEST(Predict, AShortRunCountsThePipelineFillingAndDraining) {
  const char* graph = R"(
stages:
  src: { type: debug.counter }
  a:   { type: debug.busy, in: { in: src.out } }
)";
  // 10 ms to make a frame, 10 ms to process it: on two workers 100 frames/s once the source
  // runs ahead (a worker makes the next frame while the other processes one), but a run of two
  // frames takes 30 ms. One worker does both in turn: 50 frames/s.
  const auto profile = profile_json(100, {{"src", 100, 1.0, 1.0}, {"a", 100, 1.0, 1.0}});
  EXPECT_NEAR(predicted(graph, profile, 1, 2, 2, 4000).frames_per_second, 100, 2);
  EXPECT_NEAR(predicted(graph, profile, 1, 2, 2, 2).frames_per_second, 2 / 0.030, 1);
  EXPECT_NEAR(predicted(graph, profile, 1, 1, 2, 4000).frames_per_second, 50, 1);
}

TEST(Predict, AStageMissingFromTheProfileOrABadFileIsNamed) {
  auto g = graph_from_text(kChain);
  ASSERT_TRUE(g);
  auto partial = profile_from_json(profile_json(10, {{"src", 10, 0.0, 0.0}, {"a", 10, 0.1, 0.1}}), "old.json");
  ASSERT_TRUE(partial);
  auto r = predict(*g, *partial, 4, 2, 2, 100);
  ASSERT_FALSE(r);
  EXPECT_NE(r.message().find("old.json: no stage 'b'"), std::string::npos) << r.message();

  EXPECT_NE(profile_from_json(nlohmann::json::object(), "x.json").message().find("x.json: not the --stats-json"),
            std::string::npos);
  const std::string path = ::testing::TempDir() + "/not_json.json";
  std::ofstream(path) << "{ frames: ";
  EXPECT_NE(read_profile(path).message().find("not JSON"), std::string::npos);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace graspflow
