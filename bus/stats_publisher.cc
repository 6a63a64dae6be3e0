#include "bus/stats_publisher.h"

namespace graspflow::bus {

graspflow_msgs::pipeline_stats_t to_message(const RunStats& s, const Graph& graph, uint64_t in_flight) {
  graspflow_msgs::pipeline_stats_t m;
  m.header.seq = static_cast<int64_t>(s.frames_admitted);
  m.header.utime = now_utime();
  m.header.sender = "graspflow/" + s.graph;
  m.graph = s.graph;
  m.depth = s.depth;
  m.workers = s.workers;
  m.mode = s.mode;
  m.elapsed_s = s.wall_seconds;
  m.admitted = static_cast<int64_t>(s.frames_admitted);
  m.completed = static_cast<int64_t>(s.frames_completed);
  m.dropped = static_cast<int64_t>(s.frames_dropped());
  m.failed = static_cast<int64_t>(s.frames_failed);
  m.in_flight = static_cast<int64_t>(in_flight);
  m.in_flight_max = static_cast<int64_t>(s.in_flight_max);
  m.frames_per_second = s.wall_seconds > 0 ? static_cast<double>(s.frames_completed) / s.wall_seconds : 0;
  m.latency_p50_ms = static_cast<double>(s.frame_latency.quantile_ns(0.5)) / 1e6;
  m.latency_p99_ms = static_cast<double>(s.frame_latency.quantile_ns(0.99)) / 1e6;
  for (size_t i = 0; i < s.stages.size(); ++i) {
    graspflow_msgs::stage_stats_t st;
    st.name = s.stage_names[i];
    st.type = i < graph.stages.size() ? graph.stages[i].type->contract.type : "";
    st.frames = static_cast<int64_t>(s.stages[i].frames);
    st.skipped = static_cast<int64_t>(s.stages[i].skipped);
    st.superseded = static_cast<int64_t>(s.stages[i].superseded);
    st.failed = static_cast<int64_t>(s.stages[i].failed);
    st.busy_s = static_cast<double>(s.stages[i].busy_ns) / 1e9;
    st.p50_ms = static_cast<double>(s.stages[i].latency.quantile_ns(0.5)) / 1e6;
    st.p99_ms = static_cast<double>(s.stages[i].latency.quantile_ns(0.99)) / 1e6;
    m.stages.push_back(st);
  }
  m.num_stages = static_cast<int32_t>(m.stages.size());
  for (size_t i = 0; i < s.edges.size(); ++i) {
    graspflow_msgs::edge_stats_t e;
    e.name = s.edge_names[i];
    e.packets = static_cast<int64_t>(s.edges[i].packets);
    e.queue_max = static_cast<int64_t>(s.edges[i].queue_max);
    e.drops = static_cast<int64_t>(s.edges[i].drops);
    m.edges.push_back(e);
  }
  m.num_edges = static_cast<int32_t>(m.edges.size());
  return m;
}

StatsPublisher::StatsPublisher(const Scheduler& scheduler, const Graph& graph, std::shared_ptr<LcmBus> bus,
                               std::string channel, double hz)
    : scheduler_(scheduler),
      graph_(graph),
      bus_(std::move(bus)),
      channel_(std::move(channel)),
      period_(std::chrono::nanoseconds(static_cast<int64_t>(1e9 / hz))) {
  thread_ = std::thread([this] {
    std::unique_lock lock(mutex_);
    while (!cv_.wait_for(lock, period_, [this] { return stopping_; })) {
      lock.unlock();
      publish_now();
      lock.lock();
    }
  });
}

StatsPublisher::~StatsPublisher() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  cv_.notify_all();
  thread_.join();
  publish_now();
}

void StatsPublisher::publish_now() {
  uint64_t in_flight = 0;
  const RunStats s = scheduler_.snapshot(&in_flight);
  if (bus_->publish(channel_, to_message(s, graph_, in_flight))) {
    std::lock_guard lock(mutex_);
    ++published_;
  }
}

uint64_t StatsPublisher::published() const {
  std::lock_guard lock(mutex_);
  return published_;
}

}  // namespace graspflow::bus
