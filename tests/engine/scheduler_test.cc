// The scheduler's guarantees, each checked on a graph whose right answer is known.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>
#include <mutex>
#include <filesystem>
#include <fstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "tests/engine/run_graph.h"
#include "stages/debug/join.h"
#include "stages/debug/tick.h"
#include "tests/engine/test_stages.h"

namespace graspflow::testing {
namespace {

std::vector<uint64_t> seqs(const std::string& key) {
  std::vector<uint64_t> out;
  for (const auto& e : ProbeLog::get().entries(key)) out.push_back(e[0]);
  return out;
}

std::vector<uint64_t> iota(uint64_t n) {
  std::vector<uint64_t> v(n);
  for (uint64_t i = 0; i < n; ++i) v[i] = i;
  return v;
}

class SchedulerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ProbeLog::get().clear();
    PacketLog::get().clear();
    ProvenanceLog::get().clear();
  }
};

TEST_F(SchedulerTest, FramesInFlightNeverExceedTheDepth) {
  for (auto [depth, prefetch] : {std::pair{1, 0}, std::pair{1, 4}, std::pair{2, 1}, std::pair{3, 4},
                                 std::pair{5, 0}, std::pair{8, 8}}) {
    ProbeLog::get().clear();
    const std::string yaml = R"(
pipeline: { depth: )" + std::to_string(depth) + ", prefetch: " + std::to_string(prefetch) + R"(, workers: 3 }
stages:
  src:   { type: debug.counter, params: { frames: 60 } }
  enter: { type: test.in_flight, in: { in: src.out }, params: { probe: enter } }
  work:  { type: debug.busy, in: { in: enter.out }, params: { ms: 0.2, jitter_ms: 1, mode: sleep } }
  leave: { type: test.in_flight, in: { in: work.out }, params: { probe: leave } }
)";
    RunResult r = run_text(yaml);
    ASSERT_TRUE(r.status.is_ok()) << r.status.message();
    EXPECT_EQ(r.stats.frames_completed, 60u);
    EXPECT_LE(r.stats.in_flight_max, static_cast<uint64_t>(depth)) << "depth " << depth;
    // Seen from the stages themselves, independent of the engine's own count.
    EXPECT_LE(ProbeLog::get().max_inside("in_flight"), depth) << "depth " << depth;
    // And the pipeline did fill: three workers keep min(depth, 3) frames busy.
    EXPECT_GE(r.stats.in_flight_max, static_cast<uint64_t>(std::min(depth, 3))) << "depth " << depth;
  }
}

TEST_F(SchedulerTest, SerialStageSeesFramesInOrderUnderRandomDelaysUpstream) {
  RunResult r = run_text(R"(
pipeline: { depth: 8, workers: 4 }
stages:
  src:    { type: debug.counter, params: { frames: 200 } }
  jitter: { type: debug.busy, in: { in: src.out }, params: { ms: 0, jitter_ms: 2, mode: sleep } }
  serial: { type: test.record, in: { in: jitter.out }, params: { serial: true, log: serial } }
  check:  { type: debug.check_order, in: { in: jitter.out }, params: { consecutive: true } }
)");
  ASSERT_TRUE(r.status.is_ok()) << r.status.message();
  EXPECT_EQ(r.stats.frames_completed, 200u);
  EXPECT_EQ(seqs("serial"), iota(200));
  EXPECT_EQ(ProbeLog::get().max_inside("serial"), 1);
  // The parallel stage before it really did run frames at once and out of order.
  EXPECT_GT(r.stats.in_flight_max, 1u);
}

TEST_F(SchedulerTest, ParallelStageRunsSeveralFramesAtOnce) {
  RunResult r = run_text(R"(
pipeline: { depth: 4, workers: 4 }
stages:
  src:  { type: debug.counter, params: { frames: 40 } }
  rec:  { type: test.record, in: { in: src.out }, params: { ms: 5, log: par } }
)");
  ASSERT_TRUE(r.status.is_ok());
  EXPECT_GE(ProbeLog::get().max_inside("par"), 3);
  EXPECT_LE(ProbeLog::get().max_inside("par"), 4);
}

TEST_F(SchedulerTest, JoinReceivesThePacketsOfOneFrame) {
  RunResult r = run_text(R"(
pipeline: { depth: 6, workers: 3 }
stages:
  src:  { type: debug.counter, params: { frames: 150 } }
  a:    { type: debug.busy, in: { in: src.out }, params: { ms: 0, jitter_ms: 1, mode: sleep } }
  b:    { type: debug.busy, in: { in: src.out }, params: { ms: 0.5, jitter_ms: 0.5, mode: sleep } }
  join: { type: test.join, in: { a: a.out, b: b.out } }
)");
  ASSERT_TRUE(r.status.is_ok()) << r.status.message();
  EXPECT_EQ(r.stats.frames_completed, 150u);
  EXPECT_EQ(r.stats.frames_failed, 0u);
  auto seen = seqs("join");
  std::sort(seen.begin(), seen.end());
  EXPECT_EQ(seen, iota(150));
}

TEST_F(SchedulerTest, EmptyOutputSkipsStagesThatRequireItAndTheFrameCompletes) {
  RunResult r = run_text(R"(
stages:
  src:  { type: debug.counter, params: { frames: 30 } }
  gate: { type: test.gate, in: { in: src.out }, params: { every: 3 } }
  after_gate: { type: debug.busy, in: { in: gate.out }, params: { ms: 0 } }
  rec:  { type: test.record, in: { in: after_gate.out }, params: { serial: true, log: gated } }
)");
  ASSERT_TRUE(r.status.is_ok());
  EXPECT_EQ(r.stats.frames_completed, 30u);
  EXPECT_EQ(seqs("gated"), (std::vector<uint64_t>{0, 3, 6, 9, 12, 15, 18, 21, 24, 27}));
  const int after = 2, rec = 3;
  EXPECT_EQ(r.stats.stage_names[after], "after_gate");
  EXPECT_EQ(r.stats.stages[after].frames, 10u);
  EXPECT_EQ(r.stats.stages[after].skipped, 20u);
  EXPECT_EQ(r.stats.stages[rec].skipped, 20u);
}

TEST_F(SchedulerTest, OptionalInputLetsTheStageRunWithoutIt) {
  RunResult r = run_text(R"(
stages:
  src:  { type: debug.counter, params: { frames: 12 } }
  gate: { type: test.gate, in: { in: src.out }, params: { every: 4 } }
  join: { type: test.join, in: { a: src.out, b: src.out, c: gate.out } }
)");
  ASSERT_TRUE(r.status.is_ok()) << r.status.message();
  auto entries = ProbeLog::get().entries("join");
  ASSERT_EQ(entries.size(), 12u);
  for (const auto& e : entries) EXPECT_EQ(e[1], e[0] % 4 == 0 ? 1u : 0u) << "frame " << e[0];
}

TEST_F(SchedulerTest, OptionalInputMayBeLeftUnconnected) {
  RunResult r = run_text(R"(
stages:
  src:  { type: debug.counter, params: { frames: 5 } }
  join: { type: test.join, in: { a: src.out, b: src.out } }
)");
  ASSERT_TRUE(r.status.is_ok());
  EXPECT_EQ(ProbeLog::get().entries("join").size(), 5u);
}

TEST_F(SchedulerTest, WindowHoldsThePreviousPacketsAndTheStageStaysParallel) {
  RunResult r = run_text(R"(
pipeline: { depth: 6, workers: 3 }
stages:
  src:  { type: debug.counter, params: { frames: 80 } }
  work: { type: debug.busy, in: { in: src.out }, params: { ms: 0, jitter_ms: 1.5, mode: sleep } }
  win:  { type: test.window, in: { in: { from: work.out, window: 3 } } }
  slow: { type: test.record, in: { in: work.out }, params: { ms: 2, log: unused } }
)");
  ASSERT_TRUE(r.status.is_ok()) << r.status.message();
  auto entries = ProbeLog::get().entries("window");
  ASSERT_EQ(entries.size(), 80u);
  for (const auto& e : entries) {
    const uint64_t f = e[0];
    std::vector<uint64_t> expected;
    for (uint64_t k = f >= 2 ? f - 2 : 0; k <= f; ++k) expected.push_back(k);
    EXPECT_EQ(std::vector<uint64_t>(e.begin() + 1, e.end()), expected) << "frame " << f;
  }
}

TEST_F(SchedulerTest, WindowSkipsFramesThatCarriedNothing) {
  RunResult r = run_text(R"(
stages:
  src:  { type: debug.counter, params: { frames: 12 } }
  gate: { type: test.gate, in: { in: src.out }, params: { every: 2 } }
  win:  { type: test.window, in: { in: { from: gate.out, window: 2 } } }
)");
  ASSERT_TRUE(r.status.is_ok());
  auto entries = ProbeLog::get().entries("window");
  ASSERT_EQ(entries.size(), 6u);  // odd frames carry nothing: the stage is skipped
  for (const auto& e : entries) {
    if (e[0] == 0) EXPECT_EQ(e, (std::vector<uint64_t>{0, 0}));
    else EXPECT_EQ(e, (std::vector<uint64_t>{e[0], e[0] - 2, e[0]}));
  }
}

// A fast source, a slow consumer behind a queue of one: the policy decides what is lost.
std::string overflow_graph(const std::string& policy) {
  return R"(
pipeline: { depth: 8, workers: 2 }
stages:
  src:  { type: debug.counter, params: { frames: 40 } }
  slow: { type: test.record, in: { in: { from: src.out, capacity: 1, policy: )" + policy +
         R"( } }, params: { serial: true, ms: 2, log: slow } }
)";
}

TEST_F(SchedulerTest, BlockPolicyHoldsTheProducerAndLosesNothing) {
  RunResult r = run_text(overflow_graph("block"));
  ASSERT_TRUE(r.status.is_ok());
  EXPECT_EQ(r.stats.frames_completed, 40u);
  EXPECT_EQ(r.stats.edges[0].drops, 0u);
  EXPECT_EQ(r.stats.edges[0].queue_max, 1u);
  EXPECT_EQ(seqs("slow"), iota(40));
}

TEST_F(SchedulerTest, DropNewestPolicyDropsTheIncomingFrameAndCountsIt) {
  RunResult r = run_text(overflow_graph("drop_newest"));
  ASSERT_TRUE(r.status.is_ok());
  const uint64_t drops = r.stats.edges[0].drops;
  EXPECT_GT(drops, 10u);
  EXPECT_EQ(r.stats.dropped_by_reason.at("queue full: src.out->slow.in"), drops);
  EXPECT_EQ(r.stats.frames_completed + drops, 40u);
  EXPECT_TRUE(r.stats.balanced());
  EXPECT_LE(r.stats.edges[0].queue_max, 1u);
  auto seen = seqs("slow");
  EXPECT_EQ(seen.size(), r.stats.frames_completed);
  EXPECT_EQ(seen[0], 0u);
  EXPECT_EQ(seen[1], 1u);  // the first queued frame survives; later arrivals were dropped
}

TEST_F(SchedulerTest, DropOldestPolicyDropsTheQueuedFrameAndKeepsTheNewest) {
  RunResult r = run_text(overflow_graph("drop_oldest"));
  ASSERT_TRUE(r.status.is_ok());
  const uint64_t drops = r.stats.edges[0].drops;
  EXPECT_GT(drops, 10u);
  EXPECT_EQ(r.stats.dropped_by_reason.at("queue full: src.out->slow.in"), drops);
  EXPECT_TRUE(r.stats.balanced());
  auto seen = seqs("slow");
  EXPECT_EQ(seen.back(), 39u);  // the freshest frame always gets through
  EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));
}

TEST_F(SchedulerTest, RealtimeModeDropsAtAdmissionWhenThePipelineIsFull) {
  RunResult r = run_text(R"(
pipeline: { depth: 2, workers: 2, mode: realtime }
stages:
  src:  { type: debug.counter, params: { frames: 100, rate: 2000 } }
  slow: { type: test.record, in: { in: src.out }, params: { serial: true, ms: 2, log: slow } }
)");
  ASSERT_TRUE(r.status.is_ok());
  EXPECT_EQ(r.stats.frames_admitted, 100u);
  EXPECT_GT(r.stats.dropped_by_reason["admission"], 30u);
  EXPECT_TRUE(r.stats.balanced());
  EXPECT_LE(r.stats.in_flight_max, 2u);
  EXPECT_EQ(seqs("slow").size(), r.stats.frames_completed);
}

TEST_F(SchedulerTest, DropFramePolicyCountsTheFailureAndGoesOn) {
  std::vector<std::string> reported;
  RunOptions options;
  std::mutex m;
  options.on_failure = [&](const std::string& s) {
    std::lock_guard lock(m);
    reported.push_back(s);
  };
  RunResult r = run_text(R"(
pipeline: { on_error: drop_frame }
stages:
  src:  { type: debug.counter, params: { frames: 20 } }
  fail: { type: debug.fail_on, in: { in: src.out }, params: { frames: "3,7" } }
  rec:  { type: test.record, in: { in: fail.out }, params: { serial: true, log: rec } }
)",
                         options);
  EXPECT_TRUE(r.status.is_ok()) << r.status.message();
  EXPECT_EQ(r.stats.frames_failed, 2u);
  EXPECT_EQ(r.stats.frames_completed, 18u);
  EXPECT_TRUE(r.stats.balanced());
  auto seen = seqs("rec");
  EXPECT_EQ(std::count(seen.begin(), seen.end(), 3u), 0);
  EXPECT_EQ(std::count(seen.begin(), seen.end(), 7u), 0);
  ASSERT_EQ(reported.size(), 2u);
  std::sort(reported.begin(), reported.end());
  EXPECT_EQ(reported[0], "stage 'fail' failed on frame 3: failing on purpose");
}

// on_frame_done hears of every frame the source made, once, with its fate: completed, failed
// (drop_frame), or dropped at admission in real time.
TEST_F(SchedulerTest, EveryFrameIsReportedDoneOnceWithItsOutcome) {
  std::mutex m;
  std::map<uint64_t, int> times;
  std::map<FrameDone::Outcome, int> outcomes;
  RunOptions options;
  options.on_frame_done = [&](const FrameDone& d) {
    std::lock_guard lock(m);
    ++times[d.seq];
    ++outcomes[d.outcome];
    EXPECT_EQ(d.source_seq, d.seq) << "a source that does not number its frames: the engine's numbers";
  };
  RunResult r = run_text(R"(
pipeline: { on_error: drop_frame, depth: 3, workers: 2 }
stages:
  src:  { type: debug.counter, params: { frames: 40 } }
  fail: { type: debug.fail_on, in: { in: src.out }, params: { frames: "3,7" } }
  rec:  { type: test.record, in: { in: fail.out }, params: { ms: 1, log: rec } }
)",
                         options);
  ASSERT_TRUE(r.status.is_ok()) << r.status.message();
  EXPECT_EQ(times.size(), 40u);
  for (const auto& [seq, n] : times) EXPECT_EQ(n, 1) << "frame " << seq;
  EXPECT_EQ(outcomes[FrameDone::Outcome::Failed], 2);
  EXPECT_EQ(outcomes[FrameDone::Outcome::Completed], 38);

  times.clear();
  outcomes.clear();
  RunResult live = run_text(R"(
pipeline: { mode: realtime, depth: 2 }
stages:
  src:  { type: debug.counter, params: { frames: 100, rate: 2000 } }
  slow: { type: test.record, in: { in: src.out }, params: { serial: true, ms: 2, log: slow } }
)",
                            options);
  ASSERT_TRUE(live.status.is_ok());
  EXPECT_EQ(times.size(), 100u);
  EXPECT_EQ(static_cast<uint64_t>(outcomes[FrameDone::Outcome::Dropped]), live.stats.dropped_by_reason["admission"]);
  EXPECT_GT(outcomes[FrameDone::Outcome::Dropped], 0);
  EXPECT_EQ(static_cast<uint64_t>(outcomes[FrameDone::Outcome::Completed]), live.stats.frames_completed);
}

// A slow serial planner behind a fast real-time source: with `supersede` on its input it takes
// the newest frame ready each time and passes the older ones (counted superseded, not dropped
// or failed), so the frames it plans have waited far less since capture than when it plans
// every frame it gets in order. Offline, supersede changes nothing: every frame is planned.
TEST_F(SchedulerTest, ANewerFrameSupersedesTheOlderOnesWaitingAtAStage) {
  const auto graph = [](bool supersede, const std::string& mode, double ms) {
    return "pipeline: { mode: " + mode + R"(, depth: 4, workers: 2 }
stages:
  src:  { type: debug.counter, params: { frames: 120, rate: 200 } }
  plan: { type: test.record, in: { in: { from: src.out, supersede: )" + (supersede ? "true" : "false") +
           " } }, params: { serial: true, ms: " + std::to_string(ms) + R"(, log: plan } }
)";
  };
  const auto median_wait_ms = [] {
    std::vector<uint64_t> us;
    for (const auto& e : ProbeLog::get().entries("plan")) us.push_back(e[1]);
    std::sort(us.begin(), us.end());
    return us.empty() ? 0.0 : static_cast<double>(us[us.size() / 2]) / 1000;
  };
  RunResult in_order = run_text(graph(false, "realtime", 20));
  ASSERT_TRUE(in_order.status.is_ok()) << in_order.status.message();
  const double in_order_ms = median_wait_ms();
  EXPECT_EQ(in_order.stats.stages[1].superseded, 0u);

  ProbeLog::get().clear();
  std::mutex m;
  uint64_t last_completed = 0;
  RunOptions options;
  options.on_frame_done = [&](const FrameDone& d) {
    std::lock_guard lock(m);
    if (d.outcome == FrameDone::Outcome::Completed) last_completed = std::max(last_completed, d.seq);
  };
  RunResult newest = run_text(graph(true, "realtime", 20), options);
  ASSERT_TRUE(newest.status.is_ok()) << newest.status.message();
  const double newest_ms = median_wait_ms();
  const auto planned = seqs("plan");
  const StageStats& plan = newest.stats.stages[1];
  EXPECT_GT(plan.superseded, 10u);
  EXPECT_EQ(plan.frames + plan.superseded, newest.stats.frames_completed)
      << "every frame admitted is planned or superseded: none is dropped or failed for it";
  EXPECT_EQ(newest.stats.frames_failed, 0u);
  EXPECT_TRUE(newest.stats.balanced());
  EXPECT_TRUE(std::is_sorted(planned.begin(), planned.end()));
  EXPECT_EQ(planned.back(), last_completed) << "the newest frame is never superseded (the source's last may be "
                                               "dropped at admission, real time)";
  RecordProperty("median_wait_ms_in_order", std::to_string(in_order_ms));
  RecordProperty("median_wait_ms_superseding", std::to_string(newest_ms));
  EXPECT_LT(newest_ms, in_order_ms / 2) << "median wait from capture to planning: " << newest_ms << " ms with supersede, "
                                        << in_order_ms << " ms in order";

  ProbeLog::get().clear();
  RunResult offline = run_text(graph(true, "offline", 1));
  ASSERT_TRUE(offline.status.is_ok());
  EXPECT_EQ(offline.stats.stages[1].superseded, 0u);
  EXPECT_EQ(seqs("plan"), iota(120));
}

TEST_F(SchedulerTest, StopPolicyDrainsAndFailsTheRunNamingStageAndFrame) {
  RunResult r = run_text(R"(
pipeline: { on_error: stop, depth: 4 }
stages:
  src:  { type: debug.counter, params: { frames: 1000 } }
  fail: { type: debug.fail_on, in: { in: src.out }, params: { frames: "5" } }
  rec:  { type: test.record, in: { in: fail.out }, params: { ms: 1, log: rec } }
)");
  ASSERT_FALSE(r.status.is_ok());
  EXPECT_EQ(r.status.message(), "stage 'fail' failed on frame 5: failing on purpose");
  EXPECT_EQ(r.stats.frames_failed, 1u);
  EXPECT_LT(r.stats.frames_admitted, 20u);
  EXPECT_TRUE(r.stats.balanced());
  // Every other frame that was admitted completed: nothing accepted was lost.
  EXPECT_EQ(r.stats.frames_completed, r.stats.frames_admitted - 1);
}

TEST_F(SchedulerTest, ExceptionInAStageIsReportedAsAFailure) {
  RunResult r = run_text(R"(
pipeline: { on_error: drop_frame }
stages:
  src:   { type: debug.counter, params: { frames: 10 } }
  throw: { type: test.throw, in: { in: src.out }, params: { every: 5 } }
)");
  EXPECT_TRUE(r.status.is_ok());
  EXPECT_EQ(r.stats.frames_failed, 2u);  // frames 0 and 5
  EXPECT_EQ(r.stats.stages[1].failed, 2u);
}

TEST_F(SchedulerTest, StageThatFailsToOpenStopsTheRunBeforeAnyFrame) {
  RunResult r = run_text(R"(
stages:
  src:  { type: debug.counter, params: { frames: 10 } }
  fail: { type: test.fail_open, in: { in: src.out }, params: { message: "the camera is unplugged" } }
)");
  ASSERT_FALSE(r.status.is_ok());
  EXPECT_NE(r.status.message().find("stage 'fail' failed to open: the camera is unplugged"), std::string::npos)
      << r.status.message();
  EXPECT_EQ(r.stats.frames_admitted, 0u);
}

TEST_F(SchedulerTest, ATickingStageIsTickedBetweenFramesAndUntilItsWorkIsDone) {
  // Two workers and a parallel stage: without the engine's serialising, ticks would meet calls.
  RunResult r = run_text(R"(
pipeline: { depth: 4, workers: 2 }
stages:
  src:  { type: debug.counter, params: { frames: 20 } }
  tick: { type: test.ticker, in: { in: src.out }, params: { tick_ms: 1, work_ticks: 40 } }
)");
  ASSERT_TRUE(r.status.is_ok()) << r.status.message();
  const auto e = ProbeLog::get().entries("ticker");
  ASSERT_EQ(e.size(), 1u);
  EXPECT_GE(e[0][0], 40u) << "ticked until the last frame's 40 ticks of work were done";
  EXPECT_EQ(e[0][1], 0u) << "no tick ran while process() did";
  EXPECT_EQ(e[0][2], 0u) << "closed only once it was no longer busy";
}

TEST_F(SchedulerTest, ATickThatFailsStopsTheRunNamingTheStage) {
  RunResult r = run_text(R"(
stages:
  src:  { type: debug.counter, params: { frames: 1000, rate: 200 } }
  tick: { type: test.ticker, in: { in: src.out }, params: { tick_ms: 1, fail_on_tick: 5 } }
)");
  ASSERT_FALSE(r.status.is_ok());
  EXPECT_EQ(r.status.message(), "stage 'tick' failed between frames: tick 5 failed");
  EXPECT_LT(r.stats.frames_admitted, 1000u) << "the source stopped";
}

TEST_F(SchedulerTest, ASettingsRuleFailsTheGraphAtLoadWithTheStagesPlace) {
  const Diagnostics d = load_errors(R"(
stages:
  src:  { type: debug.counter, params: { frames: 10 } }
  fail: { type: debug.fail_on, in: { in: src.out }, params: { frames: "3,x" } }
)");
  EXPECT_NE(d.str().find("test.yaml:4:3: error: stage 'fail': parameter 'frames': 'x' is not a sequence number"),
            std::string::npos)
      << d.str();
}

TEST_F(SchedulerTest, StopRequestDrainsEveryFrameInFlight) {
  auto graph = graph_from_text(R"(
pipeline: { depth: 4, workers: 2 }
stages:
  src:  { type: debug.counter, params: { frames: 0, rate: 500 } }
  work: { type: debug.busy, in: { in: src.out }, params: { ms: 3, mode: sleep } }
  rec:  { type: test.record, in: { in: work.out }, params: { serial: true, log: rec } }
)");
  ASSERT_TRUE(graph);
  Scheduler scheduler(*graph, {});
  std::thread stopper([&] {
    while (scheduler.progress().completed < 20) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    scheduler.request_stop();
  });
  RunResult r = scheduler.run();
  stopper.join();
  ASSERT_TRUE(r.status.is_ok());
  EXPECT_GE(r.stats.frames_completed, 20u);
  EXPECT_EQ(r.stats.frames_completed, r.stats.frames_admitted);
  EXPECT_EQ(r.stats.frames_dropped(), 0u);
  EXPECT_EQ(seqs("rec"), iota(r.stats.frames_completed));
}

TEST_F(SchedulerTest, StopRequestAlsoDrainsTheFramesPrefetchedAtTheGate) {
  for (int prefetch : {0, 1, 4}) {
    ProbeLog::get().clear();
    auto graph = graph_from_text(R"(
pipeline: { depth: 2, workers: 1, prefetch: )" + std::to_string(prefetch) + R"( }
stages:
  src:  { type: debug.counter, params: { frames: 0 } }
  rec:  { type: test.record, in: { in: src.out }, params: { serial: true, ms: 3, log: rec } }
)");
    ASSERT_TRUE(graph);
    Scheduler scheduler(*graph, {});
    std::thread stopper([&] {
      while (scheduler.progress().completed < 5) std::this_thread::sleep_for(std::chrono::milliseconds(1));
      scheduler.request_stop();
    });
    RunResult r = scheduler.run();
    stopper.join();
    EXPECT_EQ(r.stats.frames_completed, r.stats.frames_admitted) << "prefetch " << prefetch;
    EXPECT_EQ(seqs("rec"), iota(r.stats.frames_completed)) << "prefetch " << prefetch;
  }
}

// Offline, the source is a task on the workers (as parallel_pipeline runs its first filter):
// `workers` threads run everything, and the thread that called run() runs no stage. Realtime,
// the source keeps the calling thread, so that it makes frames by its clock however busy the
// workers are.
TEST_F(SchedulerTest, OfflineTheWorkersRunTheSourceAndRealtimeTheCallingThreadDoes) {
  for (const std::string mode : {"offline", "realtime"}) {
    ProbeLog::get().clear();
    auto graph = graph_from_text(R"(
pipeline: { depth: 4, workers: 2, mode: )" + mode + R"( }
stages:
  src:  { type: test.thread_source, params: { frames: 200 } }
  slow: { type: debug.busy, in: { in: src.out }, params: { ms: 0.2 } }
  sink: { type: test.thread_sink, in: { in: slow.out } }
)");
    ASSERT_TRUE(graph);
    Scheduler scheduler(*graph, {});
    const uint64_t caller = std::hash<std::thread::id>()(std::this_thread::get_id());
    RunResult r = scheduler.run();
    ASSERT_TRUE(r.status.is_ok()) << r.status.message();
    std::set<uint64_t> source_threads, sink_threads;
    for (const auto& e : ProbeLog::get().entries("thread_source")) source_threads.insert(e[1]);
    for (const auto& e : ProbeLog::get().entries("thread_sink")) sink_threads.insert(e[1]);
    EXPECT_FALSE(sink_threads.count(caller)) << mode << ": a stage ran on the caller's thread";
    EXPECT_LE(sink_threads.size(), 2u) << mode;
    if (mode == "offline") {
      EXPECT_EQ(r.stats.frames_completed, 200u);
      EXPECT_FALSE(source_threads.count(caller)) << "offline: the source ran on the caller's thread";
      std::set<uint64_t> all = source_threads;
      all.insert(sink_threads.begin(), sink_threads.end());
      EXPECT_LE(all.size(), 2u) << "offline: more threads than the two workers ran stages";
    } else {
      EXPECT_EQ(source_threads, std::set<uint64_t>{caller}) << "realtime: the source left the caller's thread";
    }
  }
}

// A source that ends while every worker waits for it: the run ends, nothing is left over.
TEST_F(SchedulerTest, OfflineARunWhoseSourceEndsAtOnceOrAfterAFewFramesEnds) {
  for (int frames : {0, 1, 3}) {
    ProbeLog::get().clear();
    RunResult r = run_text(R"(
pipeline: { depth: 4, workers: 2 }
stages:
  src:  { type: test.thread_source, params: { frames: )" + std::to_string(frames) + R"( } }
  sink: { type: test.thread_sink, in: { in: src.out } }
)");
    EXPECT_TRUE(r.status.is_ok());
    EXPECT_EQ(r.stats.frames_admitted, static_cast<uint64_t>(frames));
    EXPECT_EQ(r.stats.frames_completed, static_cast<uint64_t>(frames));
    EXPECT_EQ(seqs("thread_sink").size(), static_cast<size_t>(frames));
  }
}

// The lead chain (engine/scheduler.h): offline, where the source feeds a fused chain, the
// worker that makes a frame runs that chain on it at once, as parallel_pipeline carries a
// token through its filters: every frame's source call and sink ran on one thread, while the
// two workers both made frames.
TEST_F(SchedulerTest, OfflineTheWorkerThatMakesAFrameRunsTheChainItFeeds) {
  RunResult r = run_text(R"(
pipeline: { depth: 4, workers: 2 }
stages:
  src:  { type: test.thread_source, params: { frames: 400 } }
  work: { type: debug.busy, in: { in: src.out }, params: { ms: 0.05 } }
  sink: { type: test.thread_sink, in: { in: work.out } }
)");
  ASSERT_TRUE(r.status.is_ok()) << r.status.message();
  EXPECT_EQ(r.stats.frames_completed, 400u);
  std::map<uint64_t, uint64_t> made_on;
  std::set<uint64_t> makers;
  for (const auto& e : ProbeLog::get().entries("thread_source")) made_on[e[0]] = e[1], makers.insert(e[1]);
  const auto sunk = ProbeLog::get().entries("thread_sink");
  ASSERT_EQ(sunk.size(), 400u);
  for (const auto& e : sunk) EXPECT_EQ(e[1], made_on.at(e[0])) << "frame " << e[0] << " changed threads";
  EXPECT_EQ(makers.size(), 2u) << "one worker made every frame: the source's turn was not passed on";
  // The link the chain took is counted as a queue would count it.
  EXPECT_EQ(r.stats.edges[0].packets, 400u);
  EXPECT_EQ(r.stats.edges[0].queue_max, 0u);
}

// A lead chain's source that fails on some calls: those frames are counted failed, named, and
// the run goes on with the others, in order past a serial stage.
TEST_F(SchedulerTest, ALeadChainsSourceThatFailsAFrameCountsItAndGoesOn) {
  std::vector<std::string> reported;
  std::mutex m;
  RunOptions options;
  options.on_failure = [&](const std::string& s) {
    std::lock_guard lock(m);
    reported.push_back(s);
  };
  RunResult r = run_text(R"(
pipeline: { depth: 3, workers: 2, on_error: drop_frame }
stages:
  src:  { type: test.thread_source, params: { frames: 30, fail_every: 4 } }
  work: { type: debug.busy, in: { in: src.out }, params: { ms: 0, jitter_ms: 1, mode: sleep } }
  rec:  { type: test.record, in: { in: work.out }, params: { serial: true, log: rec } }
)",
                         options);
  ASSERT_TRUE(r.status.is_ok()) << r.status.message();
  EXPECT_EQ(r.stats.frames_failed, 8u);  // calls 0, 4, ..., 28
  EXPECT_EQ(r.stats.frames_completed, 22u);
  EXPECT_TRUE(r.stats.balanced());
  std::vector<uint64_t> expected;
  for (uint64_t seq = 0; seq < 30; ++seq)
    if (seq % 4 != 0) expected.push_back(seq);
  EXPECT_EQ(seqs("rec"), expected);
  ASSERT_EQ(reported.size(), 8u);
  std::sort(reported.begin(), reported.end());
  EXPECT_EQ(reported[0], "stage 'src' failed on frame 0: failing on purpose");
}

// The engine benchmark's join-heavy graph: eight branches of every frame, joined by
// debug.join, which fails a frame whose branches came from different frames.
TEST_F(SchedulerTest, EightBranchesOfEachFrameAreJoinedBackTogether) {
  std::string yaml = "pipeline: { depth: 4, workers: 2 }\nstages:\n  src: { type: debug.counter, params: { frames: 300 } }\n";
  std::string join = "  join: { type: debug.join, in: { ";
  for (int i = 1; i <= 8; ++i) {
    yaml += "  b" + std::to_string(i) + ": { type: debug.busy, in: { in: src.out }, params: { ms: 0, jitter_ms: 0.1 } }\n";
    join += (i > 1 ? ", in" : "in") + std::to_string(i) + ": b" + std::to_string(i) + ".out";
  }
  yaml += join + " } }\n  rec: { type: test.record, in: { in: join.out }, params: { log: rec } }\n";
  RunResult r = run_text(yaml);
  ASSERT_TRUE(r.status.is_ok()) << r.status.message();
  EXPECT_EQ(r.stats.frames_completed, 300u);
  EXPECT_EQ(r.stats.frames_failed, 0u);
  auto got = seqs("rec");
  std::sort(got.begin(), got.end());
  EXPECT_EQ(got, iota(300));
}

// Branches that take microseconds go to the workers in shares (engine/scheduler.h: a worker
// runs its share of the short tasks ready, then does their bookkeeping in one hold): each
// frame's eight still join as one, and a branch's failures fail exactly their frames.
TEST_F(SchedulerTest, ShortBranchesTakenInSharesStillJoinByFrameAndFailOnlyTheirFrames) {
  std::string yaml = "pipeline: { depth: 4, workers: 2, on_error: drop_frame }\nstages:\n"
                     "  src: { type: debug.counter, params: { frames: 400 } }\n";
  std::string join = "  join: { type: debug.join, in: { ";
  for (int i = 1; i <= 8; ++i) {
    const std::string b = "b" + std::to_string(i);
    yaml += i == 3 ? "  b3: { type: debug.fail_on, in: { in: src.out }, params: { every: 10 } }\n"
                   : "  " + b + ": { type: debug.busy, in: { in: src.out }, params: { ms: 0 } }\n";
    join += (i > 1 ? ", in" : "in") + std::to_string(i) + ": " + b + ".out";
  }
  yaml += join + " } }\n  rec: { type: test.record, in: { in: join.out }, params: { log: rec } }\n";
  RunResult r = run_text(yaml);
  ASSERT_TRUE(r.status.is_ok()) << r.status.message();
  EXPECT_EQ(r.stats.frames_failed, 40u);  // 0, 10, ..., 390: b3's, and no join of mixed frames
  EXPECT_EQ(r.stats.frames_completed, 360u);
  EXPECT_TRUE(r.stats.balanced());
  auto got = seqs("rec");
  std::sort(got.begin(), got.end());
  std::vector<uint64_t> expected;
  for (uint64_t seq = 0; seq < 400; ++seq)
    if (seq % 10 != 0) expected.push_back(seq);
  EXPECT_EQ(got, expected);
}

TEST(DebugJoin, TicksOfDifferentFramesFailTheFrameNamingTheInput) {
  const Contract contract = debug::JoinStage::contract();
  std::vector<std::vector<Packet>> inputs(contract.inputs.size());
  inputs[0].push_back(Packet::make<debug::Tick>(debug::Tick{5}, 5, Clock::time_point{}));
  inputs[2].push_back(Packet::make<debug::Tick>(debug::Tick{5}, 5, Clock::time_point{}));
  inputs[5].push_back(Packet::make<debug::Tick>(debug::Tick{6}, 6, Clock::time_point{}));
  debug::JoinStage join;
  FrameContext frame(contract, 5, Clock::time_point{}, std::move(inputs), nullptr);
  const Status s = join.process(frame);
  ASSERT_FALSE(s.is_ok());
  EXPECT_NE(s.message().find("in6 carries tick 6, in1 tick 5"), std::string::npos) << s.message();

  std::vector<std::vector<Packet>> same(contract.inputs.size());
  same[0].push_back(Packet::make<debug::Tick>(debug::Tick{7}, 7, Clock::time_point{}));
  same[7].push_back(Packet::make<debug::Tick>(debug::Tick{7}, 7, Clock::time_point{}));
  FrameContext ok(contract, 7, Clock::time_point{}, std::move(same), nullptr);
  ASSERT_TRUE(join.process(ok).is_ok());
  EXPECT_EQ(ok.outputs()[0].get<debug::Tick>().value, 7u);
}

TEST_F(SchedulerTest, MaxFramesEndsTheSource) {
  RunOptions options;
  options.max_frames = 7;
  RunResult r = run_text(R"(
stages:
  src: { type: debug.counter, params: { frames: 0 } }
  rec: { type: test.record, in: { in: src.out } }
)",
                         options);
  EXPECT_EQ(r.stats.frames_completed, 7u);
  // A lead chain's source turn held through a paced call while the other worker finishes the
  // frame before and finds the turn taken: the last frame is still the max_frames-th.
  options.max_frames = 20;
  for (int run = 0; run < 3; ++run) {
    RunResult paced = run_text(R"(
pipeline: { depth: 4, workers: 2 }
stages:
  src:  { type: debug.counter, params: { frames: 0, rate: 2000 } }
  work: { type: debug.busy, in: { in: src.out }, params: { ms: 0.2 } }
)",
                               options);
    ASSERT_EQ(paced.stats.frames_admitted, 20u) << "run " << run;
    ASSERT_EQ(paced.stats.frames_completed, 20u) << "run " << run;
  }
}

TEST_F(SchedulerTest, CpuTimeTellsWorkFromWaiting) {
  RunOptions options;
  options.cpu_time = true;
  RunResult r = run_text(R"(
pipeline: { depth: 2, workers: 2 }
stages:
  src:   { type: debug.counter, params: { frames: 20 } }
  spin:  { type: debug.busy, in: { in: src.out }, params: { ms: 3, mode: spin } }
  sleep: { type: debug.busy, in: { in: spin.out }, params: { ms: 3, mode: sleep } }
)",
                         options);
  ASSERT_TRUE(r.status.is_ok());
  const StageStats &spin = r.stats.stages[1], &sleep = r.stats.stages[2];
  // Spinning is work and sleeping is not, however loaded the machine is (which only lowers
  // the spinning stage's share of its wall time).
  EXPECT_LT(sleep.cpu_ns, sleep.busy_ns / 10);
  EXPECT_GT(spin.cpu_ns, 10 * sleep.cpu_ns);
  EXPECT_LE(spin.cpu_ns, spin.busy_ns + 1000000);
  EXPECT_TRUE(r.stats.to_json()["stages"]["spin"].contains("cpu_seconds"));
  EXPECT_FALSE(run_text("stages:\n  src: { type: debug.counter, params: { frames: 2 } }\n").stats.to_json()["stages"]["src"].contains("cpu_seconds"));
}

TEST_F(SchedulerTest, FusedChainKeepsEveryStagesAccountsThroughSkipsAndFailures) {
  // src -> gate -> a -> fail -> b -> rec: gate, a, fail and b are parallel with one edge each,
  // so one worker runs each frame through them in one go.
  RunResult r = run_text(R"(
pipeline: { depth: 4, workers: 2, on_error: drop_frame }
stages:
  src:  { type: debug.counter, params: { frames: 30 } }
  gate: { type: test.gate, in: { in: src.out }, params: { every: 2 } }
  a:    { type: debug.busy, in: { in: gate.out }, params: { ms: 0.2, jitter_ms: 0.5 } }
  fail: { type: debug.fail_on, in: { in: a.out }, params: { frames: "4,9" } }
  b:    { type: debug.busy, in: { in: fail.out }, params: { ms: 0 } }
  rec:  { type: test.record, in: { in: b.out }, params: { serial: true, log: rec } }
)");
  ASSERT_TRUE(r.status.is_ok()) << r.status.message();
  const auto stage = [&](const std::string& name) {
    const auto at = std::find(r.stats.stage_names.begin(), r.stats.stage_names.end(), name);
    return r.stats.stages.at(static_cast<size_t>(at - r.stats.stage_names.begin()));
  };
  const auto packets = [&](const std::string& edge) {
    const auto at = std::find(r.stats.edge_names.begin(), r.stats.edge_names.end(), edge);
    return r.stats.edges.at(static_cast<size_t>(at - r.stats.edge_names.begin())).packets;
  };
  // Even frames pass the gate; frame 4 fails; 9 is odd, so it never reaches `fail`.
  EXPECT_EQ(r.stats.frames_failed, 1u);
  EXPECT_EQ(r.stats.frames_completed, 29u);
  EXPECT_EQ(stage("a").frames, 15u);
  EXPECT_EQ(stage("a").skipped, 15u);
  EXPECT_EQ(stage("fail").frames, 15u);
  EXPECT_EQ(stage("fail").failed, 1u);
  EXPECT_EQ(stage("b").frames, 14u);
  EXPECT_EQ(stage("b").skipped, 15u);  // the odd frames; frame 4 had failed, so it is not skipped
  std::vector<uint64_t> expected;
  for (uint64_t k = 0; k < 30; k += 2)
    if (k != 4) expected.push_back(k);
  EXPECT_EQ(seqs("rec"), expected);
  // A fused link counts its packets like a queue would (empty markers included).
  EXPECT_EQ(packets("gate.out->a.in"), 30u);
  EXPECT_EQ(packets("a.out->fail.in"), 30u);
  EXPECT_EQ(packets("fail.out->b.in"), 29u);  // none for the failed frame
  EXPECT_EQ(packets("b.out->rec.in"), 29u);
}

TEST_F(SchedulerTest, FusedLinkFromAStagesSecondOutputCarriesThatOutput) {
  // `two` has one edge out, from its second port: the link to `a` is fused, and `a` must get
  // the second output's packet (value + 1000), which the window probe records by sequence.
  RunResult r = run_text(R"(
pipeline: { depth: 4, workers: 2 }
stages:
  src: { type: debug.counter, params: { frames: 12 } }
  two: { type: test.two_out, in: { in: src.out } }
  a:   { type: debug.fail_on, in: { in: two.second }, params: { frames: "" } }
  keep: { type: test.keep, in: { in: a.out }, params: { log: second } }
)");
  ASSERT_TRUE(r.status.is_ok()) << r.status.message();
  const auto kept = PacketLog::get().packets("second");
  ASSERT_EQ(kept.size(), 12u);
  for (const Packet& p : kept) EXPECT_EQ(p.get<debug::Tick>().value, p.seq() + 1000);
}

TEST_F(SchedulerTest, TraceHasOneSlicePerStagePerFrame) {
  RunOptions options;
  options.trace = true;
  RunResult r = run_text(R"(
stages:
  src: { type: debug.counter, params: { frames: 9 } }
  a:   { type: debug.busy, in: { in: src.out }, params: { ms: 0 } }
  b:   { type: debug.busy, in: { in: a.out }, params: { ms: 0 } }
)",
                         options);
  ASSERT_TRUE(r.trace);
  EXPECT_EQ(r.trace->slices(), 27u);
}

TEST_F(SchedulerTest, AStageThatReadsProvenanceSeesEveryCallBeforeItOnTheFrameInOrder) {
  // src -> a -> b -> probe: a, b and the probe are fused into one task (the calls of a and b are
  // not yet in the frame's record when the probe runs), the source's call is.
  const int64_t before = utime_now();
  RunResult r = run_text(R"(
graph: prov
pipeline: { depth: 3, workers: 2 }
stages:
  src:   { type: debug.counter, params: { frames: 6 } }
  a:     { type: debug.busy, in: { in: src.out }, params: { ms: 0.3, mode: sleep } }
  b:     { type: debug.busy, in: { in: a.out }, params: { ms: 0.3, mode: sleep } }
  probe: { type: test.provenance, in: { in: b.out } }
)");
  ASSERT_TRUE(r.status.is_ok()) << r.status.message();
  const auto frames = ProvenanceLog::get().frames("provenance");
  ASSERT_EQ(frames.size(), 6u);
  for (const auto& [seq, p] : frames) {
    EXPECT_EQ(p.origin, "graspflow/prov");
    ASSERT_EQ(p.stages.size(), 3u) << "frame " << seq;
    const std::vector<std::string> names = {"src", "a", "b"};
    for (size_t i = 0; i < 3; ++i) {
      const StageCall& c = p.stages[i];
      EXPECT_EQ(c.stage, names[i]);
      EXPECT_EQ(c.process, "graspflow/prov");
      EXPECT_LE(c.start_utime, c.end_utime);
      if (i > 0) {
        EXPECT_LE(p.stages[i - 1].end_utime, c.start_utime) << "a chain: each call after the one before";
      }
    }
    EXPECT_GE(p.stages[1].end_utime - p.stages[1].start_utime, 250) << "a sleeps 0.3 ms";
    EXPECT_GE(p.capture_utime, before);
    EXPECT_LE(p.capture_utime, p.stages[0].end_utime);
    EXPECT_LE(p.stages[2].end_utime, utime_now());
  }
}

TEST_F(SchedulerTest, ASourceThatContinuesAnotherProcesssRecordExtendsItAndTheTraceSaysWhereItCameFrom) {
  RunOptions options;
  options.trace = true;
  RunResult r = run_text(R"(
graph: perception
pipeline: { depth: 2, workers: 2 }
stages:
  src:   { type: test.arrived }
  work:  { type: debug.busy, in: { in: src.out }, params: { ms: 0.1, mode: sleep } }
  probe: { type: test.provenance, in: { in: work.out } }
)",
                         options);
  ASSERT_TRUE(r.status.is_ok()) << r.status.message();
  const auto frames = ProvenanceLog::get().frames("provenance");
  ASSERT_EQ(frames.size(), 3u);
  for (const auto& [seq, p] : frames) {
    const int64_t t = 1000 + 10 * static_cast<int64_t>(seq);
    EXPECT_EQ(p.capture_utime, t) << "the frame's capture is the first process's";
    EXPECT_EQ(p.origin, "graspflow/camera");
    ASSERT_EQ(p.stages.size(), 3u);
    EXPECT_EQ(p.stages[0].process, "graspflow/camera");
    EXPECT_EQ(p.stages[0].start_utime, t);
    EXPECT_EQ(p.stages[0].end_utime, t + 5);
    EXPECT_EQ(p.stages[1].process, "graspflow/perception");
    EXPECT_EQ(p.stages[1].stage, "src");
    EXPECT_EQ(p.stages[2].stage, "work");
    EXPECT_GT(p.stages[1].start_utime, t + 5) << "this process's calls on its own clock, now";
  }

  // The trace names the process, puts its time 0 on the utime clock and marks each source
  // slice with the process its frame came from: what `graspflow trace` joins traces by.
  ASSERT_TRUE(r.trace);
  const auto path = std::filesystem::temp_directory_path() / ("prov_trace_" + std::to_string(getpid()) + ".json");
  ASSERT_TRUE(r.trace->write(path.string(), r.stats.stage_names, 2));
  std::ifstream in(path);
  const nlohmann::json doc = nlohmann::json::parse(in);
  std::filesystem::remove(path);
  EXPECT_EQ(doc["metadata"]["process"], "graspflow/perception");
  const int64_t origin = doc["metadata"]["origin_utime"].get<int64_t>();
  EXPECT_GT(origin, frames.begin()->second.stages[0].end_utime);
  EXPECT_LE(origin, frames.begin()->second.stages[1].start_utime);
  int sources = 0, others = 0;
  for (const auto& e : doc["traceEvents"]) {
    if (e["ph"] != "X") continue;
    if (e["name"] == "src") {
      ++sources;
      EXPECT_EQ(e["args"]["from"], "graspflow/camera");
      EXPECT_EQ(e["args"]["sent_utime"].get<int64_t>(), 1006 + 10 * e["args"]["frame"].get<int64_t>());
    } else {
      ++others;
      EXPECT_FALSE(e["args"].contains("from"));
    }
  }
  EXPECT_EQ(sources, 3);
  EXPECT_EQ(others, 6);
}

}  // namespace
}  // namespace graspflow::testing

TEST(RunTiming, OpeningTheStagesIsTimedApartFromTheFrames) {
  // A stage that takes 300 ms to open (a simulated scene is built there) must not count
  // against the frames' throughput: 20 frames of 2 ms take about 40 ms.
  auto r = graspflow::testing::run_text(R"(
pipeline: { depth: 1, workers: 1 }
stages:
  source: { type: debug.counter, params: { frames: 20 } }
  slow:   { type: test.slow_open, in: { in: source.out }, params: { ms: 300 } }
  work:   { type: debug.busy, in: { in: slow.out }, params: { ms: 2 } }
)");
  ASSERT_TRUE(r.status.is_ok()) << r.status.message();
  EXPECT_GE(r.stats.open_seconds, 0.3);
  EXPECT_LT(r.stats.wall_seconds, r.stats.open_seconds) << "the 300 ms of open() are not in wall_seconds";
  EXPECT_GE(r.stats.wall_seconds, 0.04);
}
