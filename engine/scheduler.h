// Scheduler: runs a Graph, at most `depth` frames at once, on a fixed pool of worker threads.
//
// How one frame moves through the engine (docs/architecture.md draws it):
//
//   the source                          engine state (one mutex)                 workers
//   ──────────                          ────────────────────────                 ───────
//   offline: a task the workers take,   admit frame f: push the source's    ◄─── finish (s, f):
//   one call at a time, when a frame    outputs onto its edges' queues            push outputs,
//   can be admitted or wait at the      (pipeline full: f waits at the gate,      mark s passed
//   gate (up to `prefetch` frames)      up to `prefetch` frames)
//   (a lead chain's: a turn, below)      │
//   realtime: its own thread; admit,     │
//   or drop if full                      ▼
//                                       schedule(): for each frame in order,
//                                       for each stage still pending on it:
//                                         dead frame          → pass it
//                                         inputs not all here → wait
//                                         serial, earlier frame not passed → wait
//                                         a block queue out would overflow → wait
//                                         a required input carries nothing → skip
//                                         otherwise           → task ─────────►  process(s, f)
//                                       a frame that every stage passed retires: completed,
//                                       dropped or failed; the worker that retires it admits
//                                       the frame waiting at the gate, so the pipeline refills
//                                       at once.
//
// Invariants the tests check: at most `depth` frames are alive; a serial stage sees frames in
// increasing order; every edge holds at most its capacity; admitted == completed + dropped +
// failed at the end of every run.
//
// Fused links: where a parallel stage's one output feeds a parallel stage's one input, and
// nothing else, the second can only ever run right after the first. The worker that runs the
// first then runs the second too, without putting the packet through the queue and without
// the lock in between: the bookkeeping for both is done once, afterwards, as if they had run
// one after the other. This is what keeps a chain of short stages cheap.
//
// The lead chain: offline, where the source's one out-edge is a link that would be fused (its
// consumer parallel, fed by nothing else), the worker that calls the source runs that chain
// on the frame at once, as oneTBB's parallel_pipeline carries a token through its filters. The
// frame's record is made, in order and counted in flight, when the worker takes the source's
// turn (under the lock, usually in the same hold as its last frame's bookkeeping); the turn is
// passed on by an atomic as soon as the source's call returns, so the next frame's call overlaps
// this frame's chain; and the frame is admitted and finished in one hold at the chain's end. A
// frame takes one hold instead of three.
//
// Why the block policy cannot deadlock: a stage starts frame g only if each of its block
// queues has room for g *and* for every earlier frame still pending at that stage. The
// earliest frame alive therefore always finds room everywhere, so it always completes.
#pragma once

#include <atomic>
#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "engine/graph.h"
#include "engine/metrics.h"
#include "engine/provenance.h"
#include "engine/stop_signal.h"
#include "engine/trace.h"

namespace graspflow {

/// A frame the engine is done with, for RunOptions::on_frame_done.
struct FrameDone {
  enum class Outcome { Completed, Dropped, Failed };
  uint64_t seq = 0;         ///< the engine's number
  uint64_t source_seq = 0;  ///< the source's (FrameContext::source_seq)
  Outcome outcome = Outcome::Completed;
};

struct RunOptions {
  uint64_t max_frames = 0;  ///< stop the source after this many frames; 0: when it ends
  bool trace = false;       ///< keep a slice per stage per frame for TraceRecorder::write
  /// Also measure each call's thread CPU time (StageStats::cpu_ns). Off by default: reading a
  /// thread's CPU clock is a system call, about 1 us per call on these machines.
  bool cpu_time = false;
  /// Called for every frame a stage fails on, with "stage 'S' failed on frame N: MESSAGE";
  /// never with the engine's lock held. Default: nothing (the count is in the stats).
  std::function<void(const std::string&)> on_failure;
  /// Called once when every stage has opened, before the source's first frame: from then a
  /// live source is listening (a procedure that feeds the graph waits for it). Not called when
  /// a stage fails to open.
  std::function<void()> on_opened;
  /// Called once for every frame the source made, when the engine is done with it (completed,
  /// dropped or failed), after whatever it published: a process that feeds the graph pictures
  /// learns which of them have been dealt with. From any engine thread, possibly two at once
  /// (it must be thread-safe), never with the engine's lock held, not necessarily in order.
  std::function<void(const FrameDone&)> on_frame_done;
};

/// A snapshot for a live progress display.
struct Progress {
  uint64_t admitted = 0;
  uint64_t completed = 0;
  uint64_t dropped = 0;
  uint64_t failed = 0;
  uint64_t in_flight = 0;
  double elapsed_seconds = 0;
};

struct RunResult {
  Status status = Status::ok();  ///< an error when a stage failed to open or close, or failed
                                 ///< a frame under on_error: stop
  RunStats stats;
  std::unique_ptr<TraceRecorder> trace;
  /// What stages had to tell the person who ran the graph (Stage::report), in graph order:
  /// the stage's name and its text.
  std::vector<std::pair<std::string, std::string>> reports;
};

class Scheduler {
 public:
  Scheduler(const Graph& graph, RunOptions options);
  ~Scheduler();
  Scheduler(const Scheduler&) = delete;
  Scheduler& operator=(const Scheduler&) = delete;

  /// Opens the stages, runs the source on the calling thread until it ends, max_frames is
  /// reached or a stop is requested, drains every frame in flight, closes the stages.
  RunResult run();

  /// Ends the run after the frames in flight: thread-safe, callable from a signal watcher.
  void request_stop();

  Progress progress() const;
  /// The metrics so far, as run() will return them at the end; for a live statistics channel.
  /// Copies every histogram under the engine's lock: meant for a few calls a second.
  RunStats snapshot(uint64_t* in_flight = nullptr) const;

 private:
  enum class Visit : uint8_t { Pending, Running, Passed };
  enum class Fate : uint8_t { Alive, Dropped, Failed };
  struct FrameRecord;
  struct Item {
    uint64_t seq;
    Packet packet;  // empty: the frame carried nothing on this edge
  };
  struct EdgeQueue {
    std::vector<Item> items;    // sorted by seq; at most the edge's capacity
    int reserved = 0;           // running tasks that will push onto this edge
    std::vector<Item> history;  // windowed edges: recent non-empty packets, sorted by seq
    EdgeStats stats;
  };
  struct Task {
    int stage;
    FrameRecord* frame;  // null: the source's task, which makes the next frame (offline mode)
    std::vector<std::vector<Packet>> inputs;
    std::vector<int> chain;  // stages fused after this one, run by the same worker (fused_edge_)
  };
  /// One stage call of a task, for finish().
  struct StepResult {
    int stage = -1;
    bool ran = false;  // false: skipped, its input carried nothing or the frame failed before it
    Status status = Status::ok();
    std::vector<Packet> outputs;
    Clock::time_point begin{}, end{};
    uint64_t cpu_ns = 0;
  };
  /// The source's next frame, made while the pipeline was full (offline mode).
  struct GateFrame {
    std::unique_ptr<FrameRecord> frame;
    std::vector<Packet> outputs;
  };
  /// Per stage, over the frames before the one being looked at in a schedule() pass.
  struct EarlierFrames {
    std::vector<int> not_passed;  // frames this stage has not passed yet
    std::vector<int> pending;     // frames this stage has not started yet
  };

  Status open_stages();
  Status close_stages();
  /// One call of the source's process() on `ctx`, without the lock.
  struct SourceCall {
    Status status = Status::ok();
    Clock::time_point end{};
    uint64_t cpu_ns = 0;
  };
  SourceCall call_source(FrameContext& ctx);
  /// Realtime mode: the source on the thread that called run(), on its own clock.
  void source_loop();
  /// A source call's frame, under the lock: counted, then admitted, left at the gate (offline,
  /// the pipeline full) or dropped (realtime, the pipeline full).
  void take_source_frame(int slot, FrameContext& ctx, Clock::time_point begin, Clock::time_point end, uint64_t cpu,
                         const Status& status, std::vector<std::string>& failures);
  /// Offline mode: the source is a task like the others, queued when it may make a frame.
  void offer_source();
  /// Offline: the source makes no more frames; the workers end once the frames in flight have.
  void end_source();
  /// Runs the source task on a worker: called and returns with the lock held.
  void run_source_task(std::unique_lock<std::mutex>& lock, int worker, std::vector<std::string>& failures);
  /// Neither a stop asked for nor max_frames made: the source may make another frame.
  bool source_may_go_on() const;
  /// A graph with a lead chain: under the lock, whether a worker may take the source's turn now.
  bool source_turn_open() const;
  /// What a worker that takes the source's turn does with its call: make a frame that runs its
  /// lead chain at once (its record already in flight), or one that waits at the gate.
  enum class SourceTurn { Lead, Gate };
  /// Takes the source's turn (source_turn_open() is true); for SourceTurn::Lead, `frame` is the
  /// new frame's record, in flight from now on.
  SourceTurn take_source_turn(FrameRecord*& frame);
  /// Calls the source and runs the lead chain on its frame without the lock, then admits and
  /// finishes the frame; called and returns with the lock held.
  void run_lead_frame(std::unique_lock<std::mutex>& lock, FrameRecord& frame, std::vector<StepResult>& steps,
                      int worker, std::vector<std::string>& failures);
  /// After a lead frame's source call, without the lock: the next call may begin.
  void release_source_turn();
  /// A frame record for the source's frame `seq`, every stage pending: a retired one reused.
  std::unique_ptr<FrameRecord> fresh_frame_record(uint64_t seq);
  /// No frame is left to make or to finish: the workers end.
  bool run_over() const;
  /// Before sleeping, a worker watches for new work for a moment without the lock (a sleep and
  /// a wake-up cost more than a short stage); returns with the lock held.
  void spin_for_work(std::unique_lock<std::mutex>& lock);
  void worker_loop(int worker);
  /// Takes the best task of ready_ (not empty), and with a short one this worker's share of the
  /// short tasks ready, and runs them; called and returns with the lock held.
  void run_next_tasks(std::unique_lock<std::mutex>& lock, std::vector<Task>& batch,
                      std::vector<std::vector<StepResult>>& steps, int worker, std::vector<std::string>& failures);
  /// Whether a task's stages have been short on this worker (under 20 us a call, summed over
  /// the task's stages), so that running several at once delays none of them by much.
  bool short_task(const Task& task, int worker) const;
  /// Runs frames' tasks (each its stage and the stages fused after it) one after the other
  /// without the lock, then finishes them in one hold; called and returns with the lock held.
  void run_tasks(std::unique_lock<std::mutex>& lock, std::vector<Task>& batch,
                 std::vector<std::vector<StepResult>>& steps, int worker, std::vector<std::string>& failures);
  bool source_has_room() const;
  void admit(std::unique_ptr<FrameRecord> frame, std::vector<Packet>& outputs, Clock::time_point now);
  /// `fused_before`: the steps of the same task that ran before it (their calls are not yet in
  /// the frame's record).
  StepResult run_step(int stage, const FrameRecord& frame, std::vector<std::vector<Packet>> inputs,
                      const std::vector<StepResult>& fused_before, Clock::time_point begin);
  /// The frame's provenance as a stage that reads it sees it: takes the lock itself.
  Provenance provenance(const FrameRecord& frame, const std::vector<StepResult>& fused_before) const;
  /// After frames' work was finished, under the lock: a schedule() pass unless nothing the
  /// work did can have let another start (`may_enable`), then the frames that are done retire,
  /// the source is offered and as many workers woken as there are more tasks. `end`: when the
  /// work ended (the frames' latency).
  void settle(Clock::time_point end, bool may_enable);
  /// A task's bookkeeping under the lock: its reservations given back, its steps finished.
  void finish(Task& task, std::vector<StepResult>& steps, int track, std::vector<std::string>& failures);
  /// Runs the stages fused after steps.back()'s, each on the packet the one before made.
  void run_fused(const FrameRecord& frame, const std::vector<int>& chain, std::vector<StepResult>& steps);
  /// The bookkeeping of steps [first, end) of one frame, run one after the other by one worker.
  void finish_steps(FrameRecord& frame, std::vector<StepResult>& steps, size_t first, int track,
                    std::vector<std::string>& failures);
  /// The edge a stage's packet goes along to the next stage of its task: its fused link, or for
  /// the source the lead chain's first link.
  int link_after(int stage) const { return stage == graph_.source ? lead_edge_ : fused_edge_[stage]; }
  void schedule();
  bool try_start(int stage, FrameRecord& frame, const EarlierFrames& earlier);
  void push(int edge, uint64_t seq, const Packet& packet);
  /// Pushes stage s's outputs for frame f onto every edge they feed (none: nothing carried).
  void push_outputs(int stage, FrameRecord& frame, const std::vector<Packet>* outputs);
  /// Room on every block queue out of `stage` for one more frame beyond `also_pending`.
  bool block_queues_have_room(int stage, size_t also_pending) const;
  /// One call's figures: frames, busy and CPU time, latency, the outputs it wrote, the trace slice.
  /// `arrived`: the source's, its frame's provenance (TraceRecorder::slice).
  /// `track`: the trace's (TraceRecorder::kSourceTrack or the worker); the figures go to the
  /// calling thread's own slot of call_stats_ (0 the source thread, 1 + w worker w).
  void record_call(int stage, int slot, uint64_t seq, uint64_t source_seq, int track, Clock::time_point begin,
                   Clock::time_point end, uint64_t cpu_ns, const Status& status, const std::vector<Packet>& outputs,
                   const Provenance* arrived = nullptr);
  /// The figures of a task's calls (the steps that ran), into the calling thread's slot, without
  /// the engine's lock; their trace slices are cut under it (finish_steps).
  void record_steps(int slot, const std::vector<StepResult>& steps);
  /// A call that failed: counted, and under on_error: stop the run's error; returns the message.
  std::string record_failure(int stage, uint64_t seq, const Status& status);
  /// The windowed inputs of `stage` keep only what a frame not yet started there needs.
  void prune_windows(int stage);
  void kill(uint64_t seq, Fate fate, const std::string& reason);
  void pass(FrameRecord& frame, int stage);
  /// `now`: when the work that let them retire ended (their latency's end; a clock reading
  /// costs more than a short stage on some machines, so the caller's last one is used).
  void retire_finished(Clock::time_point now);
  /// Whether every connected input of stage `s` has frame `seq`'s item.
  bool inputs_here(int s, uint64_t seq) const;
  /// Whether stage `s` supersedes frame `f`: real-time mode, an input of `s` with supersede,
  /// and a later live frame with every input of `s` there.
  bool newer_frame_ready(int s, const FrameRecord& f) const;
  /// Hands the frames retired so far to on_frame_done; takes the lock itself, so call it
  /// without.
  void report_done();
  void prune_history(int edge);
  FrameRecord* find_frame(uint64_t seq);
  /// Wakes as many sleeping workers as there are tasks that no spinning worker will take.
  void wake_workers(int tasks);
  /// Tells spinning workers that a task was queued or the run's end changed.
  void post_work() { work_posted_.fetch_add(1, std::memory_order_release); }
  /// The ticking stages (Stage::tick_period): the ticker thread and its end.
  void start_ticker();
  void tick_loop();
  void drain_ticking_stages();
  /// Held around every call into a ticking stage; empty for the others.
  std::unique_lock<std::mutex> call_lock(int stage);
  void fail_between_frames(int stage, const Status& status);

  const Graph& graph_;
  RunOptions options_;
  std::vector<std::unique_ptr<Stage>> stages_;
  StopSignal stop_;

  alignas(64) mutable std::mutex mutex_;  // its own line too: waiting workers try it
  std::condition_variable work_cv_;  // workers: a task is ready, or the run is over
  std::vector<std::unique_ptr<FrameRecord>> alive_;  // sorted by seq
  std::vector<std::unique_ptr<FrameRecord>> spare_frames_;  // retired, for the source's next frames
  std::vector<FrameDone> done_;  // retired, for on_frame_done (only when it is set)
  std::vector<EdgeQueue> queues_;
  /// Per edge, the packets handed over along it as a fused link (or the lead chain's): kept
  /// together, not in each queue's stats, so that finishing a chain of 16 stages touches two
  /// cache lines for them instead of 16 that the other worker last wrote.
  std::vector<uint64_t> handed_over_;
  EdgeStats edge_stats(size_t e) const;  ///< a queue's figures with its hand-overs added in
  std::vector<Task> ready_;
  std::vector<bool> serial_busy_;
  /// Per stage: its one out-edge when that link is fused (its consumer runs right after it, on
  /// the same worker, with no bookkeeping between), or -1. See the constructor for when.
  std::vector<int> fused_edge_;
  std::vector<bool> supersedes_;  // per stage: an input with `supersede`
  /// The lead chain (see the top of this file): the source's one out-edge and the stages it
  /// runs, in order; -1 and empty when the graph has none (real time, provenance read, the
  /// source's link not fusable).
  int lead_edge_ = -1;
  std::vector<int> lead_chain_;
  bool lead_ends_in_sink_ = false;  // the lead chain's last stage feeds nothing: it is the graph
  EarlierFrames earlier_;
  std::vector<int> order_checked_;  // stages whose earlier_.not_passed try_start() reads
  bool rescan_ = false;  // schedule(): a start may have enabled a frame already passed over
  std::deque<GateFrame> gate_;  // at most pipeline.prefetch frames
  // Changed under the lock; atomic because release_source_turn() reads them without it.
  std::atomic<int> idle_workers_{0};      // asleep on work_cv_
  std::atomic<int> spinning_workers_{0};  // in spin_for_work()
  // On a cache line of its own: spinning workers read it all the time, and a line shared with
  // the state the lock's holder writes would pass to and fro on each of those writes.
  alignas(64) std::atomic<uint64_t> work_posted_{0};
  char after_work_posted_[64 - sizeof(std::atomic<uint64_t>)] = {};
  bool spin_ = false;           // offline, and no more workers than cores: spin before sleeping
  bool source_on_workers_ = false;  // offline mode: the source is a task (offer_source)
  // The source's task is queued or running; with a lead chain, a worker has the source's turn.
  // Set under the lock; a lead frame's turn is given back without it (release_source_turn), so
  // atomic, on a line of its own.
  alignas(64) std::atomic<bool> source_claimed_{false};
  char after_source_claimed_[64 - sizeof(std::atomic<bool>)] = {};
  bool source_done_ = false;
  uint64_t next_seq_ = 0;
  std::string first_error_;

  // The ticker: one thread for every ticking stage, started after open() and ended after the
  // last frame, once no ticking stage is busy.
  std::vector<int> ticking_;
  std::vector<std::unique_ptr<std::mutex>> call_mutex_;  // per stage; null when it does not tick
  std::thread ticker_;
  std::mutex ticker_mutex_;
  std::condition_variable ticker_cv_;  // the ticker: stop or drain asked; run(): drained
  bool ticker_draining_ = false;
  bool ticker_stop_ = false;
  RunStats stats_;
  /// Per thread, the figures of the calls it made (StageStats' frames, busy and CPU time,
  /// latency, outputs carried), added into stats_ when they are read (stats()): two workers
  /// that each wrote the same stage's counters would pass their cache lines to and fro on every
  /// call.
  struct alignas(64) CallStats {
    /// Its thread adds a task's figures without the engine's lock, and stats() reads them under
    /// it: a lock of the slot's own, which only a read of the statistics ever contends for.
    mutable std::mutex mutex;
    std::vector<StageStats> stages;
  };
  std::vector<CallStats> call_stats_;
  /// stats_ with every thread's call figures added in; under the lock.
  RunStats stats() const;
  std::unique_ptr<TraceRecorder> trace_;
  Clock::time_point started_{};         // run() began: the stages open
  UtimeAnchor anchor_;                  // started_ on the utime clock (engine/provenance.h)
  bool keep_provenance_ = false;        // a stage reads the frames' provenance
  std::string process_name_;            // "graspflow/GRAPH": in provenance and traces
  Clock::time_point source_started_{};  // every stage is open: the source starts
};

}  // namespace graspflow
