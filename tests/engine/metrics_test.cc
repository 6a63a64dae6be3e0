#include <gtest/gtest.h>

#include <random>

#include "engine/metrics.h"

namespace graspflow {
namespace {

TEST(LatencyHistogram, QuantilesAreWithinThreePercent) {
  LatencyHistogram h;
  std::vector<uint64_t> samples;
  std::mt19937_64 rng(1);
  std::lognormal_distribution<double> d(13.0, 1.0);  // around half a millisecond, in ns
  for (int i = 0; i < 20000; ++i) samples.push_back(static_cast<uint64_t>(d(rng)));
  for (auto s : samples) h.record(s);
  std::sort(samples.begin(), samples.end());
  for (double q : {0.5, 0.95, 0.99}) {
    const double truth = static_cast<double>(samples[static_cast<size_t>(q * samples.size()) - 1]);
    EXPECT_NEAR(static_cast<double>(h.quantile_ns(q)), truth, 0.03 * truth) << "q " << q;
  }
  EXPECT_EQ(h.max_ns(), samples.back());
  EXPECT_EQ(h.count(), 20000u);
}

TEST(LatencyHistogram, SmallValuesAreExact) {
  LatencyHistogram h;
  for (uint64_t v : {5, 5, 5, 9}) h.record(v);
  EXPECT_EQ(h.quantile_ns(0.5), 5u);
  EXPECT_EQ(h.quantile_ns(1.0), 9u);
}

TEST(RunStats, JsonHasTheDocumentedKeys) {
  RunStats s;
  s.frames_admitted = 5;
  s.frames_completed = 3;
  s.frames_failed = 1;
  s.dropped_by_reason["admission"] = 1;
  s.stage_names = {"a"};
  s.stages.resize(1);
  s.edge_names = {"a.out->b.in"};
  s.edges.resize(1);
  EXPECT_TRUE(s.balanced());
  auto j = s.to_json();
  for (const char* key : {"frames_admitted", "frames_completed", "frames_dropped", "frames_failed", "in_flight_max",
                          "wall_seconds", "stages", "edges", "frame_latency_ms", "dropped_by_reason"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["frames_dropped"], 1);
  for (const char* key : {"frames", "busy_seconds", "latency_ms"}) EXPECT_TRUE(j["stages"]["a"].contains(key)) << key;
  for (const char* key : {"p50", "p95", "p99", "max"}) EXPECT_TRUE(j["stages"]["a"]["latency_ms"].contains(key));
  for (const char* key : {"queue_max", "drops"}) EXPECT_TRUE(j["edges"]["a.out->b.in"].contains(key));
}

}  // namespace
}  // namespace graspflow
