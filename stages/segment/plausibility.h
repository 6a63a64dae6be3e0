// A segmentation's check of its own masks: a mask that covers most of the frame, or nothing,
// means the stage's model of the scene does not fit (a chroma key on a real lab's background
// keys out nothing and marks the whole frame as foreground). Said once per stage, with the
// frame, so the run's log does not fill with it; the frames are still counted by the engine.
// A parallel stage checks from several workers at once: the flag is atomic.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>

#include "engine/log.h"

namespace graspflow::vision {

class MaskPlausibility {
 public:
  /// `most` is the share above which a mask is implausible (0.5: half the frame).
  MaskPlausibility(std::string stage, double most = 0.5) : stage_(std::move(stage)), most_(most) {}

  /// Checks one frame's mask share (0 when the stage found nothing); warns the first time only.
  void check(uint64_t frame, double share, const std::string& why_nothing = "") {
    if (warned_.load(std::memory_order_relaxed)) return;
    if (share > most_) {
      if (warned_.exchange(true)) return;
      log_note(stage_ + ": frame " + std::to_string(frame) + ": the mask covers " +
               std::to_string(static_cast<int>(share * 100 + 0.5)) +
               " % of the image, which is implausible for a held cloth: the background is not what this stage "
               "expects (said once)");
    } else if (share <= 0) {
      if (warned_.exchange(true)) return;
      log_note(stage_ + ": frame " + std::to_string(frame) + ": the mask is empty" +
               (why_nothing.empty() ? "" : " (" + why_nothing + ")") + " (said once)");
    }
  }

 private:
  std::string stage_;
  double most_;
  std::atomic<bool> warned_{false};
};

}  // namespace graspflow::vision
