// The subcommands of `graspflow`; each returns the process's exit status:
// 0 success, 1 a run that failed, 2 a graph file or command line that is wrong.
#pragma once

#include <signal.h>

#include <cstdint>
#include <atomic>
#include <functional>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "engine/graph_file.h"

namespace graspflow::cli {

struct RunCommand {
  std::string graph;
  Overrides overrides;
  uint64_t frames = 0;
  std::string stats_json;
  std::string trace;
  bool quiet = false;
  bool cpu_time = false;
  /// Run only this part of a split graph (split/plan.h); empty: the whole graph.
  std::string process;
};

/// Blocks SIGINT, SIGTERM (and the watcher's own SIGUSR1) in the calling thread and every thread
/// it starts later; main() calls it first, so that a signal that comes early waits for `run`'s
/// watcher instead of killing the process.
void block_watched_signals();
sigset_t watched_signals();

/// Turns SIGINT and SIGTERM into an orderly stop: the first calls `on_stop` (a run drains the
/// frames in flight, a trial ends after its motion in progress) and says `doing`, a second
/// SIGINT ends the process at once. The signals are blocked in every thread and taken by sigwait() on a thread
/// of its own, so no work happens inside a signal handler.
class SignalWatcher {
 public:
  SignalWatcher(std::function<void()> on_stop, std::string doing);
  ~SignalWatcher();
  SignalWatcher(const SignalWatcher&) = delete;
  SignalWatcher& operator=(const SignalWatcher&) = delete;

 private:
  sigset_t set_;
  std::thread thread_;
};

/// A trial in the simulated cell as a command (graspflow fold, graspflow hanging trial): runs
/// `trial`, told through `interrupted` when SIGINT asks it to end after the motion in progress,
/// then prints `text()` of its result, and writes it to `report` too when one is given. The
/// trial's status; on 2 (a setup error, already said) nothing is printed.
int cell_trial_command(const std::function<int(const std::atomic<bool>& interrupted)>& trial,
                       const std::function<std::string()>& text, const std::string& report);

int run(const RunCommand& command);
/// `graspflow check --predict`: what to predict (docs/cli.md).
struct PredictOptions {
  /// Earlier runs' statistics; empty: no prediction. Each worker count is predicted from the
  /// profile run with the nearest worker count (fewer on a tie): a profile at two workers
  /// carries what two image stages cost each other on shared memory and caches.
  std::vector<std::string> profiles;
  std::vector<int> depths, workers;
  int cores = 0;   ///< 0: std::thread::hardware_concurrency()
  int frames = 0;  ///< a run of this many frames; 0: as many as the profile's run
};

int check(const std::string& graph, const Overrides& overrides, const PredictOptions& predict = {});
int list_stages(const std::string& only_type, bool markdown);
int dot(const std::string& graph, const Overrides& overrides);

/// `graspflow keygen FILE`: a fresh command key, readable by its owner only; refuses to
/// overwrite an existing file.
int keygen(const std::string& path);
/// `graspflow spy`: lcm-spy with graspflow's types on its class path; returns only on failure.
int spy(const std::string& url);

}  // namespace graspflow::cli
