// A perception graph run live beside a procedure in the cell (graspflow fold's corner search,
// graspflow hanging trial's lowest point): on its own thread until stop(), its statistics on
// the graph's stats channel as `graspflow run` has them, and which of the world's frames it is
// done with, by the frame number its capture stamps (RunOptions::on_frame_done's source_seq).
// The procedure takes pictures and waits for each one's results with wait_for().
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>

#include "bus/bus.h"
#include "bus/signing.h"
#include "bus/stats_publisher.h"
#include "engine/graph_file.h"
#include "engine/scheduler.h"

namespace graspflow::world {

class LiveGraph {
 public:
  using Clock = std::chrono::steady_clock;
  /// `name` (the graph's file) is what errors say.
  LiveGraph(Graph graph, std::shared_ptr<bus::LcmBus> lcm, std::string name);
  ~LiveGraph();
  LiveGraph(const LiveGraph&) = delete;
  LiveGraph& operator=(const LiveGraph&) = delete;

  /// Starts the graph and waits until its stages have opened (at most `timeout_s`), or says why
  /// they did not.
  Status start(double timeout_s = 120);
  /// Asks the graph to stop and waits for it; harmless when not started.
  void stop();

  /// Until the graph is done with `frame` (at most `timeout_s`) and what it published for it has
  /// had its moment on the bus; or until the frame is known lost: the graph has finished every
  /// frame it got, and it got a later one (a capture makes frames in the world's order) or has
  /// been idle for a second since `looked_at`, when the picture was asked for.
  void wait_for(int64_t frame, Clock::time_point looked_at, double timeout_s = 30);
  bool done(int64_t frame) const;
  const Graph& graph() const { return graph_; }

 private:
  Graph graph_;
  std::shared_ptr<bus::LcmBus> lcm_;
  std::string name_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::set<int64_t> done_;  ///< the world's frames the graph is done with
  bool opened_ = false;
  std::optional<RunResult> result_;
  std::unique_ptr<Scheduler> scheduler_;
  std::optional<bus::StatsPublisher> stats_;
  std::thread thread_;
};

/// What a procedure in the cell starts from: the drivers' key, its perception graph (loaded with
/// the command line's overrides) and the graph's LCM, which the procedure shares: one --lcm-url
/// moves both. An error names the file.
struct ProcedureStart {
  bus::CommandKey key;
  Graph graph;
  std::shared_ptr<bus::LcmBus> lcm;
};
Result<ProcedureStart> start_procedure(const std::string& key_file, const std::string& graph_file,
                                       const Overrides& overrides);

}  // namespace graspflow::world
