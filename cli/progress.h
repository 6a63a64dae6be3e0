// The live one-line progress display of `graspflow run` on a terminal.
#pragma once

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>

#include "engine/scheduler.h"

namespace graspflow::cli {

/// Redraws "frames N | F frames/s | in flight K | dropped D | failed X" on stderr five times a
/// second while it lives, and clears the line when it ends.
class ProgressLine {
 public:
  explicit ProgressLine(const Scheduler& scheduler);
  ~ProgressLine();
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

 private:
  void draw();
  const Scheduler& scheduler_;
  std::mutex mutex_;
  std::condition_variable cv_;
  bool done_ = false;
  std::thread thread_;
};

}  // namespace graspflow::cli

namespace graspflow::cli {

/// "LABEL: DONE/TOTAL UNIT" on stderr, redrawn on each step, when stderr is a terminal; a
/// pipe or a file gets nothing. Thread-safe.
class CountProgress {
 public:
  CountProgress(std::string label, uint64_t total, std::string unit);
  ~CountProgress();
  void step(uint64_t n = 1);

 private:
  std::mutex mutex_;
  std::string label_, unit_;
  uint64_t done_ = 0, total_;
  bool shown_;
};

}  // namespace graspflow::cli
