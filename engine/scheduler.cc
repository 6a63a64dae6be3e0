#include "engine/scheduler.h"

#include <algorithm>
#include <cassert>
#include <ctime>
#include <filesystem>

namespace graspflow {

// ---------------------------------------------------------------------------------------------
// Frame records
// ---------------------------------------------------------------------------------------------

struct Scheduler::FrameRecord {
  uint64_t seq = 0;
  uint64_t source_seq = 0;  // the source's number for it (FrameContext::source_seq)
  Clock::time_point capture{};
  Clock::time_point admitted{};
  std::vector<Visit> visit;  // per stage
  int unpassed = 0;          // stages that have not passed this frame yet
  Fate fate = Fate::Alive;
  std::string reason;  // why it was dropped or failed
  // Provenance, kept only when a stage reads it (keep_provenance_): the record the source
  // continued (another process's), and this process's calls in the order they ended.
  Provenance inherited;
  struct Call {
    int stage;
    Clock::time_point begin, end;
  };
  std::vector<Call> calls;
};

namespace {

/// The calling thread's CPU time (CLOCK_THREAD_CPUTIME_ID), ns.
uint64_t thread_cpu_ns() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<uint64_t>(t.tv_sec) * 1'000'000'000ull + static_cast<uint64_t>(t.tv_nsec);
}

/// One turn of a wait loop: tells the core that this thread spins (x86's pause), so that the
/// other hyperthread and the memory bus are not starved.
inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

/// Takes the engine's lock as workers do: tried for a few microseconds before blocking. It is
/// held for a microsecond or two at a time, and a thread that blocks on a mutex costs the one
/// that releases it a wake-up system call (many microseconds on a virtual machine).
void lock_spinning(std::unique_lock<std::mutex>& lock) {
  constexpr auto kTry = std::chrono::microseconds(20);
  if (lock.try_lock()) return;
  const auto until = Clock::now() + kTry;
  for (unsigned i = 1;; ++i) {
    for (int k = 0; k < 16; ++k) cpu_relax();  // each try takes the lock's cache line from its holder
    if (lock.try_lock()) return;
    if (i % 4 == 0 && Clock::now() >= until) break;
  }
  lock.lock();
}

uint64_t nanos(Clock::duration d) {
  return static_cast<uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(d).count());
}

/// Runs a stage call and turns an escaping exception into an error.
template <class F>
Status guarded(F&& call) {
  try {
    return call();
  } catch (const std::exception& e) {
    return Status::error(std::string("exception: ") + e.what());
  } catch (...) {
    return Status::error("unknown exception");
  }
}

template <class T>
void insert_sorted(std::vector<T>& items, T item) {
  auto at = std::upper_bound(items.begin(), items.end(), item.seq,
                             [](uint64_t seq, const T& i) { return seq < i.seq; });
  items.insert(at, std::move(item));
}

}  // namespace

Scheduler::Scheduler(const Graph& graph, RunOptions options)
    : graph_(graph), options_(std::move(options)), call_stats_(static_cast<size_t>(graph.pipeline.workers) + 1) {
  queues_.resize(graph_.edges.size());
  handed_over_.assign(graph_.edges.size(), 0);
  serial_busy_.assign(graph_.stages.size(), false);
  stats_.graph = graph_.name;
  stats_.depth = graph_.pipeline.depth;
  stats_.workers = graph_.pipeline.workers;
  stats_.mode = to_string(graph_.pipeline.mode);
  stats_.cpu_time_measured = options_.cpu_time;
  for (const auto& s : graph_.stages) stats_.stage_names.push_back(s.name);
  stats_.stages.resize(graph_.stages.size());
  for (size_t i = 0; i < graph_.stages.size(); ++i)
    for (const auto& port : graph_.stages[i].type->contract.outputs) stats_.stages[i].outputs.push_back({port.name});
  for (const auto& e : graph_.edges) stats_.edge_names.push_back(e.name);
  // Offline, the source is a task that the workers take in turn (as oneTBB's parallel_pipeline
  // runs its first filter): no thread hands frames over, and `workers` threads run everything.
  // Realtime, the source keeps the thread that calls run() to itself: it makes frames by its
  // own clock and drops what finds no room, however busy the workers are.
  source_on_workers_ = graph_.pipeline.mode != RunMode::Realtime;
  spin_ = source_on_workers_ &&
          graph_.pipeline.workers <= static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  for (auto& slot : call_stats_) slot.stages = stats_.stages;
  for (const auto& s : graph_.stages) keep_provenance_ = keep_provenance_ || s.type->contract.provenance;
  // A graph file without a `graph:` name is named by its file.
  const std::string stem = std::filesystem::path(graph_.file).stem().string();
  process_name_ = "graspflow/" + (!graph_.name.empty() ? graph_.name : !stem.empty() ? stem : std::string("graph"));

  // A link s -> c is fused when s is a parallel stage (not the source) with exactly one edge
  // out, that edge has no window, c is parallel with that edge as its only connected input,
  // and none of c's own queues can hold c back (a block queue smaller than the depth would need
  // a reservation when c starts; a fused stage starts without the lock).
  fused_edge_.assign(graph_.stages.size(), -1);
  supersedes_.assign(graph_.stages.size(), false);
  for (const Edge& e : graph_.edges)
    if (e.supersede) supersedes_[e.to_stage] = true;
  const auto queues_never_block = [&](const StageNode& n) {
    for (const auto& port : n.output_edges)
      for (int e : port)
        if (graph_.edges[e].policy == QueuePolicy::Block && graph_.edges[e].capacity < graph_.pipeline.depth)
          return false;
    return true;
  };
  // The one edge out of stage s whose consumer may run right after s on the same worker, or -1.
  const auto fusable_link = [&](const StageNode& n) {
    size_t out = 0;
    for (const auto& port : n.output_edges) out += port.size();
    if (out != 1) return -1;
    int e = -1;
    for (const auto& port : n.output_edges)
      if (!port.empty()) e = port[0];
    const Edge& link = graph_.edges[e];
    const StageNode& c = graph_.stages[link.to_stage];
    const auto connected = std::count_if(c.input_edge.begin(), c.input_edge.end(), [](int i) { return i >= 0; });
    const bool fusable = link.window == 1 && !link.supersede && c.concurrency == Concurrency::Parallel &&
                         connected == 1 && queues_never_block(c);
    return fusable ? e : -1;
  };
  for (size_t s = 0; s < graph_.stages.size(); ++s) {
    const StageNode& n = graph_.stages[s];
    if (static_cast<int>(s) != graph_.source && n.concurrency == Concurrency::Parallel)
      fused_edge_[s] = fusable_link(n);
  }
  // The stages whose count of earlier frames not passed a start checks: serial stages, and the
  // producers of windows.
  for (size_t s = 0; s < graph_.stages.size(); ++s) {
    bool checked = graph_.stages[s].concurrency == Concurrency::Serial;
    for (const auto& port : graph_.stages[s].output_edges)
      for (int e : port) checked = checked || graph_.edges[e].window > 1;
    if (checked) order_checked_.push_back(static_cast<int>(s));
  }
  // The lead chain (scheduler.h): offline only, where the source waits for room rather than
  // dropping; not where a stage reads provenance, which it builds from the frame's record under
  // the lock while the lead frame's record is still being made.
  if (source_on_workers_ && !keep_provenance_) lead_edge_ = fusable_link(graph_.stages[graph_.source]);
  if (lead_edge_ >= 0) {
    for (int c = graph_.edges[lead_edge_].to_stage;; c = graph_.edges[fused_edge_[c]].to_stage) {
      lead_chain_.push_back(c);
      if (fused_edge_[c] < 0) break;
    }
    const auto& last_out = graph_.stages[lead_chain_.back()].output_edges;
    lead_ends_in_sink_ = std::all_of(last_out.begin(), last_out.end(), [](const auto& port) { return port.empty(); });
  }
}

Scheduler::~Scheduler() {
  if (ticker_.joinable()) {
    {
      std::lock_guard lock(ticker_mutex_);
      ticker_stop_ = true;
    }
    ticker_cv_.notify_all();
    ticker_.join();
  }
}

void Scheduler::request_stop() {
  stop_.request();
  std::lock_guard lock(mutex_);
  offer_source();  // offline: the source is not offered again, and the workers may be done
}

Progress Scheduler::progress() const {
  std::lock_guard lock(mutex_);
  Progress p;
  p.admitted = stats_.frames_admitted;
  p.completed = stats_.frames_completed;
  p.dropped = stats_.frames_dropped();
  p.failed = stats_.frames_failed;
  p.in_flight = alive_.size();
  if (started_ != Clock::time_point{})
    p.elapsed_seconds = std::chrono::duration<double>(Clock::now() - started_).count();
  return p;
}

RunStats Scheduler::snapshot(uint64_t* in_flight) const {
  std::lock_guard lock(mutex_);
  RunStats s = stats();
  if (s.edges.empty())  // still running: the edges' figures are moved in at the end
    for (size_t e = 0; e < queues_.size(); ++e) s.edges.push_back(edge_stats(e));
  if (source_started_ != Clock::time_point{} && s.wall_seconds == 0)
    s.wall_seconds = std::chrono::duration<double>(Clock::now() - source_started_).count();
  if (in_flight) *in_flight = alive_.size();
  return s;
}

// ---------------------------------------------------------------------------------------------
// Lifecycle
// ---------------------------------------------------------------------------------------------

Status Scheduler::open_stages() {
  for (const auto& node : graph_.stages) {
    auto stage = node.type->create();
    Status s = guarded([&] { return stage->open(node.params); });
    if (!s.is_ok()) return Status::error("stage '" + node.name + "' failed to open: " + s.message());
    stages_.push_back(std::move(stage));  // only opened stages are closed
  }
  return Status::ok();
}

Status Scheduler::close_stages() {
  std::string errors;
  for (size_t i = 0; i < stages_.size(); ++i) {
    Status s = guarded([&] { return stages_[i]->close(); });
    if (!s.is_ok())
      errors += (errors.empty() ? "" : "; ") + ("stage '" + graph_.stages[i].name + "' failed to close: " + s.message());
  }
  return errors.empty() ? Status::ok() : Status::error(errors);
}

RunResult Scheduler::run() {
  RunResult result;
  {
    std::lock_guard lock(mutex_);  // progress() may already be reading it
    anchor_ = UtimeAnchor();
    started_ = anchor_.steady();
  }
  if (options_.trace) trace_ = std::make_unique<TraceRecorder>(started_, anchor_.utime(), process_name_);

  Status opened = open_stages();
  {
    std::lock_guard lock(mutex_);
    source_started_ = Clock::now();
    stats_.started_utime = utime_now();
    stats_.open_seconds = std::chrono::duration<double>(source_started_ - started_).count();
  }
  if (!opened.is_ok()) {
    (void)close_stages();  // the failure to open is what the run reports
    result.status = opened;
    result.stats = stats();
    return result;
  }
  if (options_.on_opened) options_.on_opened();

  start_ticker();
  if (source_on_workers_) {
    std::lock_guard lock(mutex_);
    offer_source();
  }
  std::vector<std::thread> workers;
  for (int w = 0; w < graph_.pipeline.workers; ++w) workers.emplace_back([this, w] { worker_loop(w); });
  if (!source_on_workers_) {
    source_loop();
    {
      std::lock_guard lock(mutex_);
      source_done_ = true;
      post_work();
    }
    work_cv_.notify_all();
  }
  for (auto& t : workers) t.join();
  report_done();  // whatever the last worker retired
  const auto finished = Clock::now();
  const int64_t finished_utime = utime_now();
  drain_ticking_stages();

  Status closed = close_stages();
  for (size_t i = 0; i < stages_.size(); ++i)
    if (std::string text = stages_[i]->report(); !text.empty()) result.reports.emplace_back(graph_.stages[i].name, text);
  std::lock_guard lock(mutex_);
  assert(alive_.empty() && ready_.empty());
  stats_.wall_seconds = std::chrono::duration<double>(finished - source_started_).count();
  stats_.finished_utime = finished_utime;
  for (size_t e = 0; e < queues_.size(); ++e) stats_.edges.push_back(edge_stats(e));
  result.stats = stats();
  result.trace = std::move(trace_);
  if (!first_error_.empty())
    result.status = Status::error(first_error_);
  else if (!closed.is_ok())
    result.status = closed;
  return result;
}

// ---------------------------------------------------------------------------------------------
// The ticker: stages that act between frames
// ---------------------------------------------------------------------------------------------

std::unique_lock<std::mutex> Scheduler::call_lock(int s) {
  return call_mutex_.empty() || !call_mutex_[s] ? std::unique_lock<std::mutex>() : std::unique_lock(*call_mutex_[s]);
}

void Scheduler::start_ticker() {
  call_mutex_.resize(stages_.size());
  for (size_t s = 0; s < stages_.size(); ++s)
    if (stages_[s]->tick_period() > Clock::duration::zero()) {
      ticking_.push_back(static_cast<int>(s));
      call_mutex_[s] = std::make_unique<std::mutex>();
    }
  if (!ticking_.empty()) ticker_ = std::thread([this] { tick_loop(); });
}

void Scheduler::tick_loop() {
  std::vector<Clock::duration> period;
  for (int s : ticking_) period.push_back(stages_[s]->tick_period());
  std::vector<Clock::time_point> due(ticking_.size(), Clock::now());
  std::unique_lock lock(ticker_mutex_);
  while (!ticker_stop_) {
    auto next = *std::min_element(due.begin(), due.end());
    // Draining, busy() is asked every 10 ms: the run ends as soon as the stages are idle, not a
    // whole tick period after its last frame (a split graph's sender ticks every 2 s).
    if (ticker_draining_) next = std::min(next, Clock::now() + std::chrono::milliseconds(10));
    const bool was_draining = ticker_draining_;
    ticker_cv_.wait_until(lock, next, [&] { return ticker_stop_ || ticker_draining_ != was_draining; });
    if (ticker_stop_) break;
    const bool draining = ticker_draining_;
    lock.unlock();  // a tick may take a while; run() must still be able to ask for the drain
    bool busy = false;
    const auto now = Clock::now();
    for (size_t i = 0; i < ticking_.size(); ++i) {
      const int s = ticking_[i];
      if (now >= due[i]) {
        due[i] = now + period[i];
        Status status = Status::ok();
        {
          const auto call = call_lock(s);
          status = guarded([&] { return stages_[s]->tick(); });
        }
        if (!status.is_ok()) fail_between_frames(s, status);
      }
      if (draining) {
        const auto call = call_lock(s);
        busy = busy || stages_[s]->busy();
      }
    }
    lock.lock();
    if (draining && !busy) {
      ticker_stop_ = true;
      ticker_cv_.notify_all();
    }
  }
}

void Scheduler::drain_ticking_stages() {
  if (!ticker_.joinable()) return;
  {
    std::unique_lock lock(ticker_mutex_);
    ticker_draining_ = true;
    ticker_cv_.notify_all();
    ticker_cv_.wait(lock, [this] { return ticker_stop_; });
  }
  ticker_.join();
}

void Scheduler::fail_between_frames(int s, const Status& status) {
  const std::string message = "stage '" + graph_.stages[s].name + "' failed between frames: " + status.message();
  {
    std::lock_guard lock(mutex_);
    if (graph_.pipeline.on_error == ErrorPolicy::Stop && first_error_.empty()) {
      first_error_ = message;
      stop_.request();
      // As request_stop(): an idle source is ended now, and workers asleep with nothing to do
      // are woken if that ends the run; nothing else would wake them (one hung under TSan).
      offer_source();
    }
  }
  if (options_.on_failure) options_.on_failure(message);
}

// ---------------------------------------------------------------------------------------------
// The source: realtime on its own thread (source_loop), offline a task on the workers
// ---------------------------------------------------------------------------------------------

bool Scheduler::source_has_room() const {
  return alive_.size() < static_cast<size_t>(graph_.pipeline.depth) && block_queues_have_room(graph_.source, 0);
}

bool Scheduler::block_queues_have_room(int s, size_t also_pending) const {
  for (const auto& port : graph_.stages[s].output_edges)
    for (int e : port) {
      const Edge& def = graph_.edges[e];
      const EdgeQueue& q = queues_[e];
      if (def.policy == QueuePolicy::Block && q.items.size() + q.reserved + also_pending >= static_cast<size_t>(def.capacity))
        return false;
    }
  return true;
}

EdgeStats Scheduler::edge_stats(size_t e) const {
  EdgeStats st = queues_[e].stats;
  st.packets += handed_over_[e];
  return st;
}

RunStats Scheduler::stats() const {
  RunStats all = stats_;
  for (const CallStats& slot : call_stats_) {
    std::lock_guard lock(slot.mutex);
    for (size_t s = 0; s < all.stages.size(); ++s) {
      StageStats& to = all.stages[s];
      const StageStats& from = slot.stages[s];
      to.frames += from.frames;
      to.busy_ns += from.busy_ns;
      to.cpu_ns += from.cpu_ns;
      to.latency.merge(from.latency);
      for (size_t p = 0; p < to.outputs.size(); ++p) to.outputs[p].carried += from.outputs[p].carried;
    }
  }
  return all;
}

namespace {

/// One call's figures in a thread's slot: calls, outputs carried, busy and CPU time, latency.
void add_call(StageStats& st, Clock::time_point begin, Clock::time_point end, uint64_t cpu_ns, const Status& status,
              const std::vector<Packet>& outputs) {
  ++st.frames;
  if (status.is_ok())  // a failed call's outputs are thrown away with its frame
    for (size_t p = 0; p < outputs.size() && p < st.outputs.size(); ++p)
      if (!outputs[p].empty()) ++st.outputs[p].carried;
  st.busy_ns += nanos(end - begin);
  st.cpu_ns += cpu_ns;
  st.latency.record(nanos(end - begin));
}

}  // namespace

void Scheduler::record_call(int s, int slot, uint64_t seq, uint64_t source_seq, int track, Clock::time_point begin,
                            Clock::time_point end, uint64_t cpu_ns, const Status& status,
                            const std::vector<Packet>& outputs, const Provenance* arrived) {
  {
    CallStats& mine = call_stats_[static_cast<size_t>(slot)];
    std::lock_guard lock(mine.mutex);
    add_call(mine.stages[s], begin, end, cpu_ns, status, outputs);
  }
  if (trace_) trace_->slice(s, seq, source_seq, track, begin, end, arrived);
}

void Scheduler::record_steps(int slot, const std::vector<StepResult>& steps) {
  CallStats& mine = call_stats_[static_cast<size_t>(slot)];
  std::lock_guard lock(mine.mutex);
  for (const StepResult& r : steps)
    if (r.ran) add_call(mine.stages[r.stage], r.begin, r.end, r.cpu_ns, r.status, r.outputs);
}

std::string Scheduler::record_failure(int s, uint64_t seq, const Status& status) {
  ++stats_.stages[s].failed;
  std::string message =
      "stage '" + graph_.stages[s].name + "' failed on frame " + std::to_string(seq) + ": " + status.message();
  if (graph_.pipeline.on_error == ErrorPolicy::Stop && first_error_.empty()) {
    first_error_ = message;
    stop_.request();
  }
  return message;
}

Scheduler::SourceCall Scheduler::call_source(FrameContext& ctx) {
  const int s = graph_.source;
  const uint64_t cpu_begin = options_.cpu_time ? thread_cpu_ns() : 0;
  SourceCall r;
  {
    const auto call = call_lock(s);
    r.status = guarded([&] { return stages_[s]->process(ctx); });
  }
  r.cpu_ns = options_.cpu_time ? thread_cpu_ns() - cpu_begin : 0;
  r.end = Clock::now();
  return r;
}

void Scheduler::source_loop() {
  const int s = graph_.source;
  const StageNode& node = graph_.stages[s];
  for (uint64_t produced = 0; options_.max_frames == 0 || produced < options_.max_frames; ++produced) {
    if (stop_.requested()) return;
    const uint64_t seq = next_seq_++;  // only this thread writes it
    const auto begin = Clock::now();
    FrameContext ctx(node.type->contract, seq, begin, {}, &stop_);
    const SourceCall call = call_source(ctx);
    const Status& status = call.status;
    if (status.is_ok() && ctx.at_end_of_stream()) return;

    std::vector<std::string> failures;
    {
      std::lock_guard lock(mutex_);
      take_source_frame(0, ctx, begin, call.end, call.cpu_ns, status, failures);
      wake_workers(static_cast<int>(ready_.size()));
    }
    if (options_.on_failure)
      for (const auto& f : failures) options_.on_failure(f);
    report_done();
    if (!status.is_ok() && stop_.requested()) return;
  }
}

void Scheduler::take_source_frame(int slot, FrameContext& ctx, Clock::time_point begin, Clock::time_point end,
                                  uint64_t cpu, const Status& status, std::vector<std::string>& failures) {
  const int s = graph_.source;
  const uint64_t seq = ctx.seq();
  record_call(s, slot, seq, ctx.source_seq(), TraceRecorder::kSourceTrack, begin, end, cpu, status, ctx.outputs(),
              &ctx.provenance());
  ++stats_.frames_admitted;
  if (!status.is_ok()) {
    ++stats_.frames_failed;  // never admitted, so no retirement counts it
    failures.push_back(record_failure(s, seq, status));
    if (options_.on_frame_done) done_.push_back({seq, ctx.source_seq(), FrameDone::Outcome::Failed});
    return;
  }
  std::unique_ptr<FrameRecord> frame = fresh_frame_record(seq);
  frame->source_seq = ctx.source_seq();
  frame->capture = ctx.capture_time();
  if (keep_provenance_) {
    frame->inherited = ctx.provenance();
    frame->calls.reserve(graph_.stages.size());
    frame->calls.push_back({s, begin, end});
  }
  if (gate_.empty() && source_has_room()) {
    admit(std::move(frame), ctx.outputs(), end);
    retire_finished(end);
  } else if (graph_.pipeline.mode == RunMode::Realtime) {
    ++stats_.dropped_by_reason["admission"];
    if (options_.on_frame_done) done_.push_back({seq, frame->source_seq, FrameDone::Outcome::Dropped});
  } else {
    // Offline: the frame waits at the gate, and whichever worker frees a slot admits it. The
    // source is offered again only while the gate has room (offer_source). A stop request does
    // not cancel a frame at the gate: it was handed over, so it drains like the frames in flight.
    gate_.push_back(GateFrame{std::move(frame), std::move(ctx.outputs())});
  }
}

std::unique_ptr<Scheduler::FrameRecord> Scheduler::fresh_frame_record(uint64_t seq) {
  // A retired frame's record is used again: no allocation under the lock.
  std::unique_ptr<FrameRecord> frame;
  if (spare_frames_.empty()) {
    frame = std::make_unique<FrameRecord>();
  } else {
    frame = std::move(spare_frames_.back());
    spare_frames_.pop_back();
    frame->fate = Fate::Alive;
    frame->reason.clear();
    frame->inherited = Provenance();
    frame->calls.clear();
  }
  frame->seq = seq;
  frame->visit.assign(graph_.stages.size(), Visit::Pending);
  frame->unpassed = static_cast<int>(graph_.stages.size());
  return frame;
}

void Scheduler::offer_source() {
  if (!source_on_workers_ || source_claimed_.load() || source_done_) return;
  const bool nothing_more = !source_may_go_on();
  if (lead_edge_ >= 0) {  // the source is a turn that workers take, not a task (take_source_turn)
    if (nothing_more) end_source();
    return;
  }
  if (nothing_more) {
    end_source();  // nothing more to make; the frames in flight drain
    return;
  }
  // Made only when it can be admitted, or while fewer than `prefetch` frames wait at the gate.
  const bool room = gate_.empty() ? source_has_room() : false;
  if (!room && gate_.size() >= static_cast<size_t>(graph_.pipeline.prefetch)) return;
  source_claimed_.store(true);
  ready_.push_back(Task{graph_.source, nullptr, {}, {}});
}

void Scheduler::end_source() {
  source_done_ = true;
  post_work();
  if (run_over()) work_cv_.notify_all();
}

void Scheduler::run_source_task(std::unique_lock<std::mutex>& lock, int worker, std::vector<std::string>& failures) {
  const int s = graph_.source;
  if (stop_.requested()) {  // asked after the task was queued: no more frames
    source_claimed_.store(false);
    offer_source();
    return;
  }
  const uint64_t seq = next_seq_++;  // only the one source task at a time writes it
  lock.unlock();
  const auto begin = Clock::now();
  FrameContext ctx(graph_.stages[s].type->contract, seq, begin, {}, &stop_);
  const SourceCall call = call_source(ctx);
  lock_spinning(lock);
  source_claimed_.store(false);
  if (call.status.is_ok() && ctx.at_end_of_stream()) {
    end_source();
    return;
  }
  take_source_frame(1 + worker, ctx, begin, call.end, call.cpu_ns, call.status, failures);
  offer_source();
}

bool Scheduler::source_may_go_on() const {
  return !stop_.requested() && (options_.max_frames == 0 || next_seq_ < options_.max_frames);
}

bool Scheduler::source_turn_open() const {
  // No more frames to make: the turn stays shut, and the next offer_source() ends the source.
  if (lead_edge_ < 0 || source_done_ || source_claimed_.load() || !source_may_go_on()) return false;
  return (gate_.empty() && source_has_room()) || gate_.size() < static_cast<size_t>(graph_.pipeline.prefetch);
}

Scheduler::SourceTurn Scheduler::take_source_turn(FrameRecord*& frame) {
  source_claimed_.store(true);
  // Room in the pipeline, and no earlier frame at the gate: this frame runs its chain at once
  // and is in flight from now on, its record made now so that it stays in order among the
  // frames alive (a serial stage downstream waits for it as for any earlier frame).
  if (!gate_.empty() || !source_has_room()) return SourceTurn::Gate;
  std::unique_ptr<FrameRecord> record = fresh_frame_record(next_seq_++);
  record->visit[graph_.source] = Visit::Running;
  for (int c : lead_chain_) record->visit[c] = Visit::Running;
  frame = record.get();
  alive_.push_back(std::move(record));  // seq grows, so the list stays sorted
  stats_.in_flight_max = std::max<uint64_t>(stats_.in_flight_max, alive_.size());
  return SourceTurn::Lead;
}

void Scheduler::release_source_turn() {
  source_claimed_.store(false);
  post_work();  // a spinning worker takes it
  // Against a worker that checked the turn and is about to sleep: it counts itself idle, then
  // looks again, both sequentially consistent, so either it sees the turn free or this sees it.
  if (spinning_workers_.load() == 0 && idle_workers_.load() > 0) {
    std::lock_guard lock(mutex_);
    if (source_turn_open()) work_cv_.notify_one();
  }
}

void Scheduler::run_lead_frame(std::unique_lock<std::mutex>& lock, FrameRecord& f, std::vector<StepResult>& steps,
                               int worker, std::vector<std::string>& failures) {
  const int s = graph_.source;
  lock.unlock();
  const auto begin = Clock::now();
  FrameContext ctx(graph_.stages[s].type->contract, f.seq, begin, {}, &stop_);
  const SourceCall call = call_source(ctx);
  const bool made = call.status.is_ok() && !ctx.at_end_of_stream();
  steps.clear();
  if (made) {
    release_source_turn();  // the next frame's call overlaps this frame's chain
    StepResult source;
    source.stage = s;
    source.ran = true;
    source.outputs = std::move(ctx.outputs());
    source.begin = begin;
    source.end = call.end;
    source.cpu_ns = call.cpu_ns;
    steps.push_back(std::move(source));
    run_fused(f, lead_chain_, steps);
    record_steps(1 + worker, steps);
  }
  lock_spinning(lock);
  if (!made) {
    // The source ended, or failed: the place its frame was given is freed without a retirement.
    const auto at = std::find_if(alive_.begin(), alive_.end(), [&](const auto& a) { return a.get() == &f; });
    spare_frames_.push_back(std::move(*at));
    alive_.erase(at);
    source_claimed_.store(false);
    if (call.status.is_ok()) {
      end_source();
      return;
    }
    take_source_frame(1 + worker, ctx, begin, call.end, call.cpu_ns, call.status, failures);  // counts the failure
    offer_source();
    return;
  }
  if (trace_)  // the source's figures: record_steps
    trace_->slice(s, f.seq, ctx.source_seq(), TraceRecorder::kSourceTrack, begin, call.end, &ctx.provenance());
  ++stats_.frames_admitted;
  f.source_seq = ctx.source_seq();
  f.capture = ctx.capture_time();
  f.admitted = std::max(call.end, f.capture);
  ++handed_over_[static_cast<size_t>(lead_edge_)];  // the lead link, counted as a queue would count it
  pass(f, s);
  finish_steps(f, steps, 1, worker, failures);
  // A chain that ends in a sink, on a frame still alive, pushed nothing and freed no queue:
  // nothing new can start (the whole graph is the chain), and a pass would find nothing.
  settle(steps.back().ran ? steps.back().end : Clock::now(), !lead_ends_in_sink_ || f.fate != Fate::Alive);
}

void Scheduler::settle(Clock::time_point end, bool may_enable) {
  if (may_enable) schedule();
  retire_finished(end);
  offer_source();
  wake_workers(static_cast<int>(ready_.size()) - 1);  // this worker takes one itself
}

void Scheduler::admit(std::unique_ptr<FrameRecord> frame, std::vector<Packet>& outputs, Clock::time_point now) {
  FrameRecord& f = *frame;
  f.admitted = std::max(now, f.capture);  // `now` may be a waiting worker's, before f was made
  alive_.push_back(std::move(frame));  // seq grows, so the list stays sorted
  stats_.in_flight_max = std::max<uint64_t>(stats_.in_flight_max, alive_.size());
  push_outputs(graph_.source, f, &outputs);
  pass(f, graph_.source);
  schedule();
}

// ---------------------------------------------------------------------------------------------
// Workers
// ---------------------------------------------------------------------------------------------

void Scheduler::wake_workers(int tasks) {
  // Only as many as there is work for: waking a worker costs more than a short stage, and a
  // spinning worker takes a task without being woken.
  // Told last, just before the lock is let go, so that a spinning worker does not contend for
  // it while its holder is still queueing the tasks.
  if (source_turn_open()) ++tasks;  // a lead chain's source turn is work as a task is
  const int spinning = spinning_workers_.load();
  if (tasks > 0 && spinning > 0) post_work();
  for (int i = 0; i < std::min(tasks - spinning, idle_workers_.load()); ++i) work_cv_.notify_one();
}

bool Scheduler::run_over() const {
  if (!ready_.empty() || !alive_.empty() || !gate_.empty()) return false;
  return source_on_workers_ ? source_done_ && !source_claimed_.load() : source_done_;
}

void Scheduler::spin_for_work(std::unique_lock<std::mutex>& lock) {
  // Long enough to cover the gap between two short tasks (a source call, its frame's bookkeeping
  // on another worker), short enough that a pipeline waiting on a slow source or a camera sleeps.
  constexpr auto kSpin = std::chrono::microseconds(50);
  if (!spin_) return;
  const uint64_t seen = work_posted_.load(std::memory_order_acquire);
  ++spinning_workers_;
  lock.unlock();
  const auto until = Clock::now() + kSpin;
  for (unsigned i = 1; work_posted_.load(std::memory_order_acquire) == seen; ++i) {
    cpu_relax();
    if (i % 64 == 0 && Clock::now() >= until) break;
  }
  lock_spinning(lock);
  --spinning_workers_;
}

Provenance Scheduler::provenance(const FrameRecord& frame, const std::vector<StepResult>& fused_before) const {
  Provenance p;
  {
    std::lock_guard lock(mutex_);  // finish() adds the calls of other workers under it
    p = frame.inherited;
    if (p.capture_utime == 0) {
      p.capture_utime = anchor_.utime(frame.capture);
      p.origin = process_name_;
    }
    for (const auto& c : frame.calls)
      p.stages.push_back({process_name_, graph_.stages[c.stage].name, anchor_.utime(c.begin), anchor_.utime(c.end)});
  }
  for (const StepResult& r : fused_before)
    if (r.ran)
      p.stages.push_back({process_name_, graph_.stages[r.stage].name, anchor_.utime(r.begin), anchor_.utime(r.end)});
  return p;
}

Scheduler::StepResult Scheduler::run_step(int stage, const FrameRecord& frame,
                                          std::vector<std::vector<Packet>> inputs,
                                          const std::vector<StepResult>& fused_before, Clock::time_point begin) {
  StepResult r;
  r.stage = stage;
  r.ran = true;
  const Contract& contract = graph_.stages[stage].type->contract;
  FrameContext ctx(contract, frame.seq, frame.capture, std::move(inputs), &stop_);
  ctx.set_source_seq(frame.source_seq);
  if (contract.provenance) ctx.continue_provenance(provenance(frame, fused_before));
  r.begin = begin;
  const uint64_t cpu_begin = options_.cpu_time ? thread_cpu_ns() : 0;
  {
    const auto call = call_lock(stage);
    r.status = guarded([&] { return stages_[stage]->process(ctx); });
  }
  r.cpu_ns = options_.cpu_time ? thread_cpu_ns() - cpu_begin : 0;
  r.end = Clock::now();
  r.outputs = std::move(ctx.outputs());
  return r;
}

void Scheduler::worker_loop(int worker) {
  std::vector<std::string> failures;
  std::vector<StepResult> steps;                     // a lead frame's
  std::vector<Task> batch;                           // the tasks taken at once (run_next_tasks)
  std::vector<std::vector<StepResult>> batch_steps;  // theirs
  std::unique_lock lock(mutex_, std::defer_lock);
  lock_spinning(lock);
  const auto nothing_to_do = [this] { return ready_.empty() && !run_over() && !source_turn_open(); };
  for (;;) {
    while (nothing_to_do()) {
      spin_for_work(lock);
      if (!nothing_to_do()) break;
      ++idle_workers_;
      if (nothing_to_do()) work_cv_.wait(lock);  // looked at again once counted idle (release_source_turn)
      --idle_workers_;
    }
    // A lead chain's source turn comes after every task of a frame already made, as the
    // source's task does.
    if (ready_.empty() && source_turn_open()) {
      FrameRecord* frame = nullptr;
      if (take_source_turn(frame) == SourceTurn::Lead) {
        run_lead_frame(lock, *frame, steps, worker, failures);
      } else {
        run_source_task(lock, worker, failures);
        wake_workers(static_cast<int>(ready_.size()) - 1);
      }
    } else if (ready_.empty()) {
      break;
    } else {
      run_next_tasks(lock, batch, batch_steps, worker, failures);
    }
    if (!failures.empty() && options_.on_failure) {
      lock.unlock();  // the callback may print or take locks of its own
      for (const auto& f : failures) options_.on_failure(f);
      lock.lock();
    }
    failures.clear();
    if (!done_.empty()) {
      lock.unlock();
      report_done();
      lock.lock();
    }
  }
  work_cv_.notify_all();  // the others see the end too
}

void Scheduler::run_next_tasks(std::unique_lock<std::mutex>& lock, std::vector<Task>& batch,
                               std::vector<std::vector<StepResult>>& steps, int worker,
                               std::vector<std::string>& failures) {
  // The earliest frame first, and within it the deepest stage: finishing frames frees slots.
  // The source's task makes the next frame, so it comes after every frame already made.
  const auto order = [](const Task& t) { return t.frame ? t.frame->seq : UINT64_MAX; };
  const auto take_best = [&](auto&& eligible) {
    auto best = ready_.end();
    for (auto t = ready_.begin(); t != ready_.end(); ++t)
      if (eligible(*t) && (best == ready_.end() || order(*t) < order(*best) ||
                           (order(*t) == order(*best) && t->stage > best->stage)))
        best = t;
    if (best == ready_.end()) return false;
    batch.push_back(std::move(*best));
    *best = std::move(ready_.back());
    ready_.pop_back();
    return true;
  };
  batch.clear();
  take_best([](const Task&) { return true; });
  if (!batch.front().frame) {
    run_source_task(lock, worker, failures);
    wake_workers(static_cast<int>(ready_.size()) - 1);  // this worker takes one itself
    return;
  }
  // Short tasks go in shares: a worker takes its share of the short ones ready (all of them
  // over the number of workers), runs them one after the other and does their bookkeeping in
  // one hold. Eight short branches of a frame then cost two holds of the lock, not eight.
  const auto is_short = [&](const Task& t) { return t.frame && short_task(t, worker); };
  if (is_short(batch.front())) {
    const auto ready_short = static_cast<size_t>(std::count_if(ready_.begin(), ready_.end(), is_short)) + 1;
    const auto workers = static_cast<size_t>(graph_.pipeline.workers);
    const size_t share = (ready_short + workers - 1) / workers;
    while (batch.size() < share && take_best(is_short)) {
    }
  }
  run_tasks(lock, batch, steps, worker, failures);
}

bool Scheduler::short_task(const Task& task, int worker) const {
  // By this worker's own figures: only it writes its slot, so it reads it without the slot's
  // lock. Parallel stages only (a serial one may wait on the order of frames), not ticking
  // ones (they wait on their tick), each seen 8 times.
  constexpr uint64_t kShortNs = 20'000;
  const std::vector<StageStats>& mine = call_stats_[static_cast<size_t>(1 + worker)].stages;
  uint64_t expected = 0;
  const auto add = [&](int s) {
    const StageStats& st = mine[static_cast<size_t>(s)];
    if (graph_.stages[s].concurrency != Concurrency::Parallel || (!call_mutex_.empty() && call_mutex_[s]) ||
        st.frames < 8)
      return false;
    expected += st.busy_ns / st.frames;
    return true;
  };
  if (!add(task.stage)) return false;
  for (int c : task.chain)
    if (!add(c)) return false;
  return expected < kShortNs;
}

void Scheduler::run_tasks(std::unique_lock<std::mutex>& lock, std::vector<Task>& batch,
                          std::vector<std::vector<StepResult>>& steps, int worker,
                          std::vector<std::string>& failures) {
  lock.unlock();
  if (steps.size() < batch.size()) steps.resize(batch.size());
  // Each task's stage, then the stages fused after it, each on the packet the one before made.
  for (size_t i = 0; i < batch.size(); ++i) {
    Task& task = batch[i];
    steps[i].clear();
    steps[i].push_back(run_step(task.stage, *task.frame, std::move(task.inputs), steps[i], Clock::now()));
    run_fused(*task.frame, task.chain, steps[i]);
    record_steps(1 + worker, steps[i]);
  }
  lock_spinning(lock);
  Clock::time_point last{};
  for (size_t i = 0; i < batch.size(); ++i) {
    finish(batch[i], steps[i], worker, failures);
    last = std::max(last, steps[i].back().ran ? steps[i].back().end : Clock::now());
  }
  settle(last, true);
}

void Scheduler::run_fused(const FrameRecord& frame, const std::vector<int>& chain, std::vector<StepResult>& steps) {
  for (int c : chain) {
    const StepResult& before = steps.back();
    const Edge& link = graph_.edges[link_after(before.stage)];
    if (!before.ran || !before.status.is_ok() ||
        (before.outputs[link.from_port].empty() &&
         graph_.stages[c].type->contract.inputs[link.to_port].skips_when_empty())) {
      StepResult not_run;
      not_run.stage = c;
      steps.push_back(std::move(not_run));
      continue;
    }
    std::vector<std::vector<Packet>> inputs(graph_.stages[c].input_edge.size());
    inputs[link.to_port].push_back(before.outputs[link.from_port]);
    // One clock reading between two fused calls: the first's end is the second's beginning.
    steps.push_back(run_step(c, frame, std::move(inputs), steps, before.end));
  }
}

void Scheduler::report_done() {
  if (!options_.on_frame_done) return;
  std::vector<FrameDone> done;
  {
    std::lock_guard lock(mutex_);
    done.swap(done_);
  }
  for (const FrameDone& d : done) options_.on_frame_done(d);
}

void Scheduler::finish(Task& task, std::vector<StepResult>& steps, int track, std::vector<std::string>& failures) {
  for (const auto& port : graph_.stages[task.stage].output_edges)
    for (int e : port) --queues_[e].reserved;
  serial_busy_[task.stage] = false;
  finish_steps(*task.frame, steps, 0, track, failures);
}

void Scheduler::finish_steps(FrameRecord& f, std::vector<StepResult>& steps, size_t first, int track,
                             std::vector<std::string>& failures) {
  for (size_t i = first; i < steps.size(); ++i) {
    StepResult& r = steps[i];
    const int s = r.stage;
    if (r.ran) {
      if (trace_) trace_->slice(s, f.seq, f.source_seq, track, r.begin, r.end);  // its figures: record_steps
      if (keep_provenance_) f.calls.push_back({s, r.begin, r.end});
      if (!r.status.is_ok()) {
        failures.push_back(record_failure(s, f.seq, r.status));
        kill(f.seq, Fate::Failed, failures.back());
      }
    } else if (f.fate == Fate::Alive) {
      ++stats_.stages[s].skipped;  // a fused stage whose input carried nothing
    }
    if (i + 1 < steps.size()) {
      // A fused link: handed over directly, counted as a queue would count it.
      if (f.fate == Fate::Alive) ++handed_over_[static_cast<size_t>(link_after(s))];
    } else {
      push_outputs(s, f, r.ran ? &r.outputs : nullptr);
    }
    pass(f, s);
  }
}

// ---------------------------------------------------------------------------------------------
// Scheduling
// ---------------------------------------------------------------------------------------------

void Scheduler::schedule() {
  const size_t n = graph_.stages.size();
  // One pass over the frames in order keeps, per stage, counts over the earlier frames, so each
  // check in try_start() is O(1). Whatever a start enables later in the pass (the stage's
  // consumers on this frame, the next frame of a serial stage, a window's next frame) the same
  // pass reaches. Only two things can enable a frame the pass has already gone by: room freed
  // on a queue smaller than the depth, and a frame killed by a drop queue; try_start() then
  // sets rescan_ and the pass runs again.
  do {
    rescan_ = false;
    earlier_.not_passed.assign(n, 0);
    earlier_.pending.assign(n, 0);
    for (size_t fi = 0; fi < alive_.size(); ++fi) {
      FrameRecord& f = *alive_[fi];
      if (std::find(f.visit.begin(), f.visit.end(), Visit::Pending) == f.visit.end()) {
        // Nothing to start on f (every stage running or passed, as a chain's are from its
        // start): only the counts a check reads change, and `pending` not at all.
        for (int s : order_checked_) earlier_.not_passed[s] += f.visit[s] != Visit::Passed;
        continue;
      }
      for (size_t s = 0; s < n; ++s) {
        if (f.visit[s] == Visit::Pending) try_start(static_cast<int>(s), f, earlier_);
        earlier_.not_passed[s] += f.visit[s] != Visit::Passed;
        earlier_.pending[s] += f.visit[s] == Visit::Pending;
      }
    }
  } while (rescan_);
}

bool Scheduler::try_start(int s, FrameRecord& f, const EarlierFrames& earlier) {
  const StageNode& node = graph_.stages[s];
  if (f.fate != Fate::Alive) {
    pass(f, s);  // a dead frame passes every stage without a call
    return true;
  }

  // Serial stages take frames strictly in order.
  if (node.concurrency == Concurrency::Serial && (serial_busy_[s] || earlier.not_passed[s] > 0)) return false;

  // Every connected input has this frame's item; a window also needs its producer to have
  // passed every earlier frame, so that the window is final.
  if (!inputs_here(s, f.seq)) return false;
  for (int e : node.input_edge)
    if (e >= 0 && graph_.edges[e].window > 1 && earlier.not_passed[graph_.edges[e].from_stage] > 0) return false;

  // Room on every block queue for this frame and for each earlier frame still pending here.
  if (!block_queues_have_room(s, earlier.pending[s])) return false;

  // Superseded: a newer frame is ready here too, and an input says the newest is what counts.
  const bool superseded = newer_frame_ready(s, f);

  // Take the inputs.
  std::vector<std::vector<Packet>> inputs(node.input_edge.size());
  bool skip = false;
  for (size_t p = 0; p < node.input_edge.size(); ++p) {
    const int e = node.input_edge[p];
    if (e < 0) continue;
    EdgeQueue& q = queues_[e];
    auto it = std::find_if(q.items.begin(), q.items.end(), [&](const Item& i) { return i.seq == f.seq; });
    Packet current = std::move(it->packet);
    q.items.erase(it);
    // A queue of at least the depth can never be full (no more frames exist), so only a
    // smaller block queue can have held back its producer on an earlier frame.
    if (graph_.edges[e].policy == QueuePolicy::Block && graph_.edges[e].capacity < graph_.pipeline.depth)
      rescan_ = true;
    const int window = graph_.edges[e].window;
    if (window > 1) {
      auto end = std::lower_bound(q.history.begin(), q.history.end(), f.seq,
                                  [](const Item& i, uint64_t seq) { return i.seq < seq; });
      auto first = end - std::min<ptrdiff_t>(window - 1, end - q.history.begin());
      for (auto h = first; h != end; ++h) inputs[p].push_back(h->packet);
    }
    if (current.empty() && node.type->contract.inputs[p].skips_when_empty()) skip = true;
    inputs[p].push_back(std::move(current));
  }

  if (skip || superseded) {
    ++(superseded ? stats_.stages[s].superseded : stats_.stages[s].skipped);
    push_outputs(s, f, nullptr);
    pass(f, s);
    prune_windows(s);
    return true;
  }

  f.visit[s] = Visit::Running;
  prune_windows(s);
  for (const auto& port : node.output_edges)
    for (int e : port) ++queues_[e].reserved;
  if (node.concurrency == Concurrency::Serial) serial_busy_[s] = true;
  Task task{s, &f, std::move(inputs), {}};
  for (int c = s; fused_edge_[c] >= 0;) {
    c = graph_.edges[fused_edge_[c]].to_stage;
    f.visit[c] = Visit::Running;  // claimed: only this task runs it for this frame
    task.chain.push_back(c);
  }
  ready_.push_back(std::move(task));
  return true;
}

bool Scheduler::inputs_here(int s, uint64_t seq) const {
  for (int e : graph_.stages[s].input_edge) {
    if (e < 0) continue;
    const auto& items = queues_[e].items;
    if (!std::any_of(items.begin(), items.end(), [&](const Item& i) { return i.seq == seq; })) return false;
  }
  return true;
}

bool Scheduler::newer_frame_ready(int s, const FrameRecord& f) const {
  if (!supersedes_[s] || graph_.pipeline.mode != RunMode::Realtime) return false;
  for (const auto& g : alive_)
    if (g->seq > f.seq && g->fate == Fate::Alive && g->visit[s] == Visit::Pending && inputs_here(s, g->seq)) return true;
  return false;
}

void Scheduler::push(int e, uint64_t seq, const Packet& packet) {
  const Edge& def = graph_.edges[e];
  EdgeQueue& q = queues_[e];
  ++q.stats.packets;
  if (def.policy != QueuePolicy::Block && q.items.size() >= static_cast<size_t>(def.capacity)) {
    ++q.stats.drops;
    uint64_t victim = seq;
    if (def.policy == QueuePolicy::DropOldest) victim = std::min(seq, q.items.front().seq);
    kill(victim, Fate::Dropped, "queue full: " + def.name);
    if (victim == seq) return;
  }
  insert_sorted(q.items, Item{seq, packet});
  q.stats.queue_max = std::max<uint64_t>(q.stats.queue_max, q.items.size());
  if (def.window > 1 && !packet.empty()) {
    insert_sorted(q.history, Item{seq, packet});
    prune_history(e);
  }
}

void Scheduler::push_outputs(int s, FrameRecord& f, const std::vector<Packet>* outputs) {
  const StageNode& node = graph_.stages[s];
  for (size_t p = 0; p < node.output_edges.size(); ++p)
    for (int e : node.output_edges[p])
      if (f.fate == Fate::Alive) push(e, f.seq, outputs ? (*outputs)[p] : Packet());  // a drop may kill it
}

void Scheduler::prune_windows(int s) {
  for (int e : graph_.stages[s].input_edge)
    if (e >= 0 && graph_.edges[e].window > 1) prune_history(e);
}

void Scheduler::prune_history(int e) {
  // Keep the packets any frame not yet started at the consumer may still need: all from the
  // earliest such frame on, and the window - 1 packets before it.
  const Edge& def = graph_.edges[e];
  auto& h = queues_[e].history;
  uint64_t earliest = UINT64_MAX;
  for (const auto& f : alive_)
    if (f->visit[def.to_stage] == Visit::Pending) {
      earliest = f->seq;
      break;
    }
  auto keep_from = std::lower_bound(h.begin(), h.end(), earliest,
                                    [](const Item& i, uint64_t seq) { return i.seq < seq; });
  const ptrdiff_t before = keep_from - h.begin();
  if (before > def.window - 1) h.erase(h.begin(), h.begin() + (before - (def.window - 1)));
}

void Scheduler::kill(uint64_t seq, Fate fate, const std::string& reason) {
  FrameRecord* f = find_frame(seq);
  if (!f || f->fate != Fate::Alive) return;
  rescan_ = true;  // its pending stages pass it, also on stages a schedule() pass went by
  f->fate = fate;
  f->reason = reason;
  // Nothing of a dead frame stays queued: its slots go to the frames that can still complete.
  for (auto& q : queues_) {
    const auto is_dead = [seq](const Item& i) { return i.seq == seq; };
    q.items.erase(std::remove_if(q.items.begin(), q.items.end(), is_dead), q.items.end());
    q.history.erase(std::remove_if(q.history.begin(), q.history.end(), is_dead), q.history.end());
  }
}

void Scheduler::pass(FrameRecord& f, int s) {
  f.visit[s] = Visit::Passed;
  --f.unpassed;
}

Scheduler::FrameRecord* Scheduler::find_frame(uint64_t seq) {
  for (auto& f : alive_)
    if (f->seq == seq) return f.get();
  return nullptr;
}

void Scheduler::retire_finished(Clock::time_point now) {
  for (;;) {
    size_t kept = 0;
    bool retired = false;
    for (size_t i = 0; i < alive_.size(); ++i) {
      FrameRecord& f = *alive_[i];
      if (f.unpassed > 0) {
        alive_[kept++] = std::move(alive_[i]);
        continue;
      }
      retired = true;
      FrameDone::Outcome outcome = FrameDone::Outcome::Completed;
      switch (f.fate) {
        case Fate::Alive:
          ++stats_.frames_completed;
          // `now` is the end of the work that let them retire; a frame admitted while that
          // worker waited for the lock, and passed in its hold, retires at its admission.
          stats_.frame_latency.record(nanos(std::max(now, f.admitted) - f.admitted));
          break;
        case Fate::Dropped:
          ++stats_.dropped_by_reason[f.reason];
          outcome = FrameDone::Outcome::Dropped;
          break;
        case Fate::Failed:
          ++stats_.frames_failed;
          outcome = FrameDone::Outcome::Failed;
          break;
      }
      if (options_.on_frame_done) done_.push_back({f.seq, f.source_seq, outcome});
      spare_frames_.push_back(std::move(alive_[i]));
    }
    alive_.resize(kept);
    if (!retired) break;
    // Freed slots go to the frames at the gate; this thread then takes their first tasks.
    while (!gate_.empty() && source_has_room()) {
      GateFrame next = std::move(gate_.front());
      gate_.pop_front();
      admit(std::move(next.frame), next.outputs, now);
    }
  }
  if (run_over()) {
    post_work();
    work_cv_.notify_all();
  }
}

}  // namespace graspflow
