#include "engine/predict.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>

namespace graspflow {

const StageCost* Profile::find(const std::string& stage) const {
  for (const auto& [name, cost] : stages)
    if (name == stage) return &cost;
  return nullptr;
}

Result<Profile> profile_from_json(const nlohmann::json& j, const std::string& file) {
  const auto bad = [&](const std::string& what) { return Status::error(file + ": " + what); };
  if (!j.is_object() || !j.contains("stages") || !j["stages"].is_object() || !j.contains("frames_admitted"))
    return bad("not the --stats-json of a graspflow run (no 'stages' or 'frames_admitted')");
  Profile p;
  p.file = file;
  p.graph = j.value("graph", "");
  p.depth = j.value("depth", 0);
  p.workers = j.value("workers", 0);
  p.frames = j["frames_admitted"].get<uint64_t>();
  if (p.frames == 0) return bad("the run admitted no frame: nothing was measured");
  uint64_t reached = p.frames;  // past the source: admission drops never reached a stage
  if (j.contains("dropped_by_reason") && j["dropped_by_reason"].contains("admission"))
    reached -= std::min<uint64_t>(reached, j["dropped_by_reason"]["admission"].get<uint64_t>());
  for (const auto& [name, s] : j["stages"].items()) {
    if (!s.contains("frames") || !s.contains("busy_seconds")) return bad("stage '" + name + "' has no frames or busy_seconds");
    const double calls = s["frames"].get<double>();
    StageCost c;
    const double busy = s["busy_seconds"].get<double>();
    c.seconds_per_call = calls > 0 ? busy / calls : 0;
    c.run_fraction = reached > 0 ? std::min(1.0, calls / static_cast<double>(reached)) : 0;
    if (s.contains("cpu_seconds") && busy > 0) c.cpu_fraction = std::max(0.0, s["cpu_seconds"].get<double>() / busy);
    p.stages.emplace_back(name, c);
  }
  return p;
}

Result<Profile> read_profile(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Status::error(path + ": cannot read the profile");
  nlohmann::json j;
  try {
    in >> j;
  } catch (const std::exception& e) {
    return Status::error(path + ": not JSON: " + e.what());
  }
  return profile_from_json(j, path);
}

namespace {

// The simulated engine. Time is in seconds; work in seconds on a core of its own.
class Simulation {
 public:
  Simulation(const Graph& g, std::vector<StageCost> cost, int depth, int workers, int cores)
      : g_(g), cost_(std::move(cost)), depth_(depth), workers_(workers), cores_(cores), n_(static_cast<int>(g.stages.size())) {
    inputs_.resize(static_cast<size_t>(n_));
    for (const Edge& e : g.edges) inputs_[static_cast<size_t>(e.to_stage)].push_back(&e);
    worker_task_.assign(static_cast<size_t>(workers_), Task{});
    serial_running_.assign(static_cast<size_t>(n_), false);
    stage_busy_.assign(static_cast<size_t>(n_), 0.0);
  }

  // A run of `total` frames from the first to the last retired, as `graspflow run` measures
  // its frames/s (completed over the run's wall time: the pipeline filling and draining count).
  Prediction run(int total) {
    total_ = static_cast<uint64_t>(total);
    const double window_start = 0;
    double window_end = -1;
    int retired = 0;
    double latency_sum = 0, alive_time = 0, source_busy = 0, worker_busy = 0, core_busy = 0;
    for (int guard = 0; guard < 50 * total * (n_ + 2) && retired < total; ++guard) {
      assign_tasks();
      // Rates under core sharing: a thread's CPU part slows when more is asked than there are cores.
      double demand = 0;
      for (const Task& t : worker_task_)
        if (t.active) demand += cpu(t.stage);
      const double slow = std::max(1.0, demand / cores_);
      const auto rate = [&](int stage) {
        const double f = std::min(1.0, cpu(stage));
        const double k = cpu(stage) > 1 ? std::max(1.0, slow) : slow;
        return 1.0 / ((1 - f) + f * k);
      };
      double dt = std::numeric_limits<double>::infinity();
      for (const Task& t : worker_task_)
        if (t.active) dt = std::min(dt, t.left / rate(t.stage));
      if (!std::isfinite(dt)) break;  // nothing can move: a graph the model cannot run
      {
        alive_time += dt * static_cast<double>(alive_.size());
        // Busy as work done: a task slowed by sharing a core counts only its progress, so
        // that workers waiting for cores show the cores, not themselves, as the limit.
        for (const Task& t : worker_task_)
          if (t.active) {
            worker_busy += dt * rate(t.stage);
            if (t.stage == g_.source) source_busy += dt * rate(t.stage);
            if (g_.stages[static_cast<size_t>(t.stage)].concurrency == Concurrency::Serial)
              stage_busy_[static_cast<size_t>(t.stage)] += dt * rate(t.stage);
          }
        core_busy += dt * std::min(demand, static_cast<double>(cores_));
      }
      now_ += dt;
      for (Task& t : worker_task_)
        if (t.active) t.left -= dt * rate(t.stage);
      // Whatever finished (within rounding), finishes.
      for (Task& t : worker_task_)
        if (t.active && t.left <= 1e-12) {
          t.active = false;
          if (t.stage == g_.source) {
            source_running_ = false;
            gate_.push_back(next_seq_++);
            continue;
          }
          Frame& f = frames_.at(t.frame);
          f.running[static_cast<size_t>(t.stage)] = false;
          f.passed[static_cast<size_t>(t.stage)] = true;
          serial_running_[static_cast<size_t>(t.stage)] = false;
        }
      for (auto it = alive_.begin(); it != alive_.end();) {
        Frame& f = frames_.at(*it);
        if (std::all_of(f.passed.begin(), f.passed.end(), [](bool b) { return b; })) {
          ++retired;
          latency_sum += now_ - f.admitted;
          if (retired == total) window_end = now_;
          frames_.erase(*it);
          it = alive_.erase(it);
        } else {
          ++it;
        }
      }
      admit();
    }
    Prediction p;
    p.depth = depth_;
    p.workers = workers_;
    const double window = window_end - window_start;
    if (window_end <= window_start) return p;
    p.frames_per_second = total / window;
    p.latency_ms = latency_sum / total * 1000;
    // The busiest resource holds the throughput; when none is near full, it is each frame's
    // own path with the pipeline full: the depth.
    std::vector<std::pair<std::string, double>> use = {{"source", source_busy / window},
                                                       {"workers", worker_busy / (window * workers_)},
                                                       {"cores", core_busy / (window * cores_)}};
    for (int s = 0; s < n_; ++s)
      if (s != g_.source && g_.stages[static_cast<size_t>(s)].concurrency == Concurrency::Serial)
        use.emplace_back("stage " + g_.stages[static_cast<size_t>(s)].name + " (serial)", stage_busy_[static_cast<size_t>(s)] / window);
    // Of resources busy alike (within 1 %), the first named: the source, the workers, then
    // the cores (more workers on full cores would not help) and the serial stages.
    double most = 0;
    for (const auto& u : use) most = std::max(most, u.second);
    const auto busiest = std::find_if(use.begin(), use.end(), [&](const auto& u) { return u.second >= most - 0.01; });
    if (busiest->second >= 0.95) {
      p.bottleneck = busiest->first;
      p.bottleneck_use = std::min(1.0, busiest->second);
    } else {
      p.bottleneck = "depth";
      p.bottleneck_use = alive_time / (window * depth_);
    }
    return p;
  }

 private:
  struct Frame {
    std::vector<bool> passed, running;
    double admitted = 0;
  };
  struct Task {
    bool active = false;
    uint64_t frame = 0;
    int stage = -1;
    double left = 0;
  };

  double work(int s) const {
    const StageCost& c = cost_[static_cast<size_t>(s)];
    // The engine's own bookkeeping per call (docs/benchmarks.md: about a microsecond a frame).
    return c.run_fraction * c.seconds_per_call + 1e-6;
  }
  double cpu(int s) const { return cost_[static_cast<size_t>(s)].cpu_fraction; }

  // The source is a task on the workers (offline mode), one call at a time, taken after every
  // frame already made, while the pipeline and its gate have room (`prefetch` frames ahead).
  bool source_may_start() const {
    if (source_running_ || next_seq_ >= total_) return false;
    const size_t ahead = static_cast<size_t>(std::max(0, g_.pipeline.prefetch));
    return alive_.size() + gate_.size() < static_cast<size_t>(depth_) + ahead;
  }

  void admit() {
    while (!gate_.empty() && alive_.size() < static_cast<size_t>(depth_)) {
      const uint64_t seq = gate_.front();
      gate_.erase(gate_.begin());
      Frame f;
      f.passed.assign(static_cast<size_t>(n_), false);
      f.running.assign(static_cast<size_t>(n_), false);
      f.passed[static_cast<size_t>(g_.source)] = true;
      f.admitted = now_;
      frames_.emplace(seq, std::move(f));
      alive_.push_back(seq);
    }
  }

  bool ready(uint64_t seq, int s) const {
    const Frame& f = frames_.at(seq);
    if (f.passed[static_cast<size_t>(s)] || f.running[static_cast<size_t>(s)]) return false;
    const bool serial = g_.stages[static_cast<size_t>(s)].concurrency == Concurrency::Serial;
    if (serial && serial_running_[static_cast<size_t>(s)]) return false;
    for (uint64_t earlier : alive_) {
      if (earlier >= seq) break;
      const Frame& e = frames_.at(earlier);
      if (serial && !e.passed[static_cast<size_t>(s)]) return false;
      for (const Edge* in : inputs_[static_cast<size_t>(s)])
        if (in->window > 1 && !e.passed[static_cast<size_t>(in->from_stage)]) return false;
    }
    for (const Edge* in : inputs_[static_cast<size_t>(s)])
      if (!f.passed[static_cast<size_t>(in->from_stage)]) return false;
    return true;
  }

  // Idle workers take the earliest frame's task, and within it the deepest stage.
  void assign_tasks() {
    for (Task& w : worker_task_) {
      if (w.active) continue;
      bool found = false;
      for (uint64_t seq : alive_) {
        for (int s = n_ - 1; s >= 0 && !found; --s) {
          if (s == g_.source || !ready(seq, s)) continue;
          w = Task{true, seq, s, work(s)};
          frames_.at(seq).running[static_cast<size_t>(s)] = true;
          if (g_.stages[static_cast<size_t>(s)].concurrency == Concurrency::Serial) serial_running_[static_cast<size_t>(s)] = true;
          found = true;
        }
        if (found) break;
      }
      if (!found && source_may_start()) {
        w = Task{true, 0, g_.source, work(g_.source)};
        source_running_ = true;
        found = true;
      }
      if (!found) return;
    }
  }

  const Graph& g_;
  std::vector<StageCost> cost_;
  int depth_, workers_, cores_, n_;
  std::vector<std::vector<const Edge*>> inputs_;
  std::map<uint64_t, Frame> frames_;
  std::vector<uint64_t> alive_;  // admitted, in order
  std::vector<uint64_t> gate_;   // made, waiting for room
  std::vector<Task> worker_task_;
  std::vector<bool> serial_running_;
  std::vector<double> stage_busy_;
  bool source_running_ = false;
  uint64_t next_seq_ = 0, total_ = 0;
  double now_ = 0;
};

}  // namespace

Result<Prediction> predict(const Graph& graph, const Profile& profile, int depth, int workers, int cores, int frames) {
  if (depth < 1 || workers < 1 || cores < 1 || frames < 1)
    return Status::error("depth, workers, cores and frames must be at least 1");
  std::vector<StageCost> cost;
  for (const StageNode& s : graph.stages) {
    const StageCost* c = profile.find(s.name);
    if (!c) return Status::error(profile.file + ": no stage '" + s.name + "' (the profile is of graph '" + profile.graph + "')");
    cost.push_back(*c);
  }
  Simulation sim(graph, std::move(cost), depth, workers, cores);
  Prediction p = sim.run(frames);
  if (p.frames_per_second <= 0) return Status::error("the model could not run graph '" + graph.name + "'");
  return p;
}

}  // namespace graspflow
