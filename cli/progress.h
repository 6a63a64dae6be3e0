// The live one-line progress display of `graspflow run` on a terminal.
#pragma once

#include <atomic>
#include <condition_variable>
#include <mutex>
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
