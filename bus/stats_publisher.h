// StatsPublisher: publishes a running graph's metrics (pipeline_stats_t) at a set rate, and
// once more at the end, so that lcm-spy shows the engine live beside the results.
#pragma once

#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "bus/bus.h"
#include "engine/metrics.h"
#include "engine/scheduler.h"
#include "graspflow_msgs/pipeline_stats_t.hpp"

namespace graspflow::bus {

/// The message for a run's metrics; `in_flight` as Scheduler::snapshot gives it.
graspflow_msgs::pipeline_stats_t to_message(const RunStats& stats, const Graph& graph, uint64_t in_flight);

class StatsPublisher {
 public:
  StatsPublisher(const Scheduler& scheduler, const Graph& graph, std::shared_ptr<LcmBus> bus, std::string channel,
                 double hz);
  /// Publishes the final figures and stops.
  ~StatsPublisher();
  StatsPublisher(const StatsPublisher&) = delete;
  StatsPublisher& operator=(const StatsPublisher&) = delete;

  uint64_t published() const;

 private:
  void publish_now();

  const Scheduler& scheduler_;
  const Graph& graph_;
  std::shared_ptr<LcmBus> bus_;
  std::string channel_;
  std::chrono::nanoseconds period_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  bool stopping_ = false;
  uint64_t published_ = 0;
  std::thread thread_;
};

}  // namespace graspflow::bus
