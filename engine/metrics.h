// Metrics of a run: per stage, per edge, per frame, and the frame accounting.
//
// Every figure is kept in bounded memory (a latency histogram, not a list of samples), so a
// real-time run of days costs no more than one of seconds. The JSON written by
// `graspflow run --stats-json` is documented key by key in docs/metrics.md.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace graspflow {

/// Durations in nanoseconds, in log-spaced buckets 1/32 of an octave wide: any percentile is
/// within 3 % of the true sample; count, sum and max are exact.
class LatencyHistogram {
 public:
  void record(uint64_t ns);
  /// Adds another histogram's samples, as if they had been recorded here.
  void merge(const LatencyHistogram& other);
  uint64_t count() const { return count_; }
  uint64_t max_ns() const { return max_; }
  uint64_t sum_ns() const { return sum_; }
  /// The q-quantile (0 <= q <= 1) in nanoseconds; 0 when empty.
  uint64_t quantile_ns(double q) const;
  /// {"p50", "p95", "p99", "max"} in milliseconds.
  nlohmann::json summary_ms() const;

 private:
  static constexpr int kSubBits = 5;
  static constexpr int kLinear = 64;  // values below this are exact
  static constexpr int kBuckets = kLinear + (64 - 6) * (1 << kSubBits);
  static int bucket_of(uint64_t ns);
  static uint64_t bucket_floor(int bucket);

  std::array<uint64_t, kBuckets> counts_{};
  uint64_t count_ = 0;
  uint64_t sum_ = 0;
  uint64_t max_ = 0;
};

/// One declared output of a stage: on how many frames it carried something. An output that a
/// stage leaves unwritten carries nothing (no corner found, no grasp planned), and a run's
/// figures say so: "0 of 30 frames" must be read, not hidden behind "30 completed".
struct OutputCount {
  std::string port;
  uint64_t carried = 0;  ///< successful calls that wrote it
};

struct StageStats {
  uint64_t frames = 0;   ///< process() calls that returned
  uint64_t skipped = 0;  ///< frames passed without a call: a required input carried nothing
  /// Frames passed without a call because a newer one was ready (an input with `supersede`,
  /// real-time mode); their outputs carry nothing, so the stages after skip them.
  uint64_t superseded = 0;
  uint64_t failed = 0;   ///< process() calls that returned an error or threw
  uint64_t busy_ns = 0;  ///< wall time inside process(), summed
  uint64_t cpu_ns = 0;   ///< the calling thread's CPU time inside process(), summed: below busy_ns
                         ///< when the thread waited (for a core, for I/O, sleeping)
  LatencyHistogram latency;  ///< time inside process(), per call
  std::vector<OutputCount> outputs;  ///< in the contract's order
  /// Frames that reached the stage: called, skipped or superseded.
  uint64_t frames_reached() const { return frames + skipped + superseded; }
};

struct EdgeStats {
  uint64_t packets = 0;    ///< packets (and empty markers) pushed
  uint64_t queue_max = 0;  ///< high water of the queue
  uint64_t drops = 0;      ///< packets whose frame the policy dropped
};

struct RunStats {
  std::string graph;
  int depth = 0;
  int workers = 0;
  std::string mode;
  double open_seconds = 0;  ///< opening the stages (a simulated scene is made there), before the source
  double wall_seconds = 0;  ///< from the source's start to the last frame retired
  /// The same two moments on the wall clock (microseconds since the Unix epoch), so that runs
  /// of several processes (the parts of a split graph) can be laid end to end.
  int64_t started_utime = 0;
  int64_t finished_utime = 0;
  bool cpu_time_measured = false;  ///< StageStats::cpu_ns is filled in (RunOptions::cpu_time)

  uint64_t frames_admitted = 0;   ///< handed to the engine by the source
  uint64_t frames_completed = 0;  ///< every stage passed them
  uint64_t frames_failed = 0;     ///< a stage failed on them
  std::map<std::string, uint64_t> dropped_by_reason;  ///< "admission", "queue full: EDGE"
  uint64_t in_flight_max = 0;
  LatencyHistogram frame_latency;  ///< capture to completion, completed frames only

  std::vector<std::string> stage_names;  ///< topological order
  std::vector<StageStats> stages;
  std::vector<std::string> edge_names;
  std::vector<EdgeStats> edges;

  uint64_t frames_dropped() const;
  /// admitted == completed + dropped + failed: true at the end of every run.
  bool balanced() const { return frames_admitted == frames_completed + frames_dropped() + frames_failed; }
  nlohmann::json to_json() const;
};

}  // namespace graspflow
