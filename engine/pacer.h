// SourcePacer: a source's frames at a set rate, each due at first + k / rate, so that a late
// frame does not delay the ones after it.
#pragma once

#include <cstdint>

#include "engine/stage.h"

namespace graspflow {

class SourcePacer {
 public:
  /// `rate` in frames/s; 0 paces nothing (as fast as the pipeline admits).
  explicit SourcePacer(double rate = 0) : rate_(rate) {}

  /// Sleeps until the next frame is due and stamps its capture time; false when the run is
  /// stopping first (the source should then end its stream).
  bool wait(FrameContext& frame) {
    if (rate_ <= 0) return true;
    if (paced_ == 0) first_ = Clock::now();
    const auto due = first_ + std::chrono::duration_cast<Clock::duration>(
                                  std::chrono::duration<double>(static_cast<double>(paced_) / rate_));
    ++paced_;
    if (!frame.sleep_until(due)) return false;
    frame.set_capture_time(Clock::now());
    return true;
  }

 private:
  double rate_;
  int64_t paced_ = 0;
  Clock::time_point first_{};
};

}  // namespace graspflow
