#include "world/live_graph.h"

#include "bus/lcm_section.h"
#include "engine/log.h"
#include "engine/registry.h"

namespace graspflow::world {

LiveGraph::LiveGraph(Graph graph, std::shared_ptr<bus::LcmBus> lcm, std::string name)
    : graph_(std::move(graph)), lcm_(std::move(lcm)), name_(std::move(name)) {}

LiveGraph::~LiveGraph() { stop(); }

Status LiveGraph::start(double timeout_s) {
  RunOptions options;
  options.on_failure = [](const std::string& message) { log_note(message); };
  options.on_opened = [this] {
    std::lock_guard lock(mutex_);
    opened_ = true;
    changed_.notify_all();
  };
  options.on_frame_done = [this](const FrameDone& d) {
    std::lock_guard lock(mutex_);
    done_.insert(static_cast<int64_t>(d.source_seq));
    changed_.notify_all();
  };
  scheduler_ = std::make_unique<Scheduler>(graph_, options);
  const bus::LcmSection section = bus::LcmSection::of(graph_);
  if (!section.stats_channel.empty()) stats_.emplace(*scheduler_, graph_, lcm_, section.stats_channel, section.stats_hz);
  thread_ = std::thread([this] {
    RunResult r = scheduler_->run();
    std::lock_guard lock(mutex_);
    result_ = std::move(r);
    changed_.notify_all();
  });
  std::unique_lock lock(mutex_);
  changed_.wait_for(lock, std::chrono::duration<double>(timeout_s), [&] { return opened_ || result_.has_value(); });
  if (result_) return Status::error(name_ + ": " + result_->status.message());
  if (!opened_) return Status::error(name_ + ": its stages did not open within " + std::to_string(timeout_s) + " s");
  return Status::ok();
}

void LiveGraph::stop() {
  if (!scheduler_) return;
  scheduler_->request_stop();
  if (thread_.joinable()) thread_.join();
  stats_.reset();
}

bool LiveGraph::done(int64_t frame) const {
  std::lock_guard lock(mutex_);
  return done_.count(frame) > 0;
}

void LiveGraph::wait_for(int64_t frame, Clock::time_point looked_at, double timeout_s) {
  const auto give_up = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout_s));
  std::optional<Clock::time_point> idle_since;
  while (Clock::now() < give_up) {
    bool later_done = false;
    {
      std::unique_lock lock(mutex_);
      if (done_.count(frame)) {
        lock.unlock();
        std::this_thread::sleep_for(std::chrono::milliseconds(100));  // what it published, sent before, arrives
        return;
      }
      later_done = !done_.empty() && *done_.rbegin() > frame;
    }
    const Progress p = scheduler_->progress();
    const bool idle = p.admitted == p.completed + p.dropped + p.failed;
    if (!idle) idle_since.reset();
    else if (!idle_since) idle_since = Clock::now();
    if (idle && (later_done || Clock::now() - std::max(*idle_since, looked_at) > std::chrono::seconds(1))) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

Result<ProcedureStart> start_procedure(const std::string& key_file, const std::string& graph_file,
                                       const Overrides& overrides) {
  auto key = bus::CommandKey::load(key_file);
  if (!key) return key.status();
  Diagnostics diags;
  auto graph = load_graph(graph_file, overrides, StageRegistry::global(), diags);
  if (!graph) return Status::error(diags.str() + graph_file + ": not loaded");
  auto lcm = bus::LcmBus::open(bus::LcmSection::of(*graph).url);
  if (!lcm) return lcm.status();
  return ProcedureStart{std::move(*key), std::move(*graph), *lcm};
}

}  // namespace graspflow::world
