// debug.busy: holds a worker for a set time per frame, then passes its tick on.
//
// The stand-in for real work in tests and benchmarks: `spin` burns the CPU like an image
// stage would, `sleep` only holds the worker. `jitter_ms` adds a pseudo-random extra time that
// depends on the frame's sequence number alone, so runs repeat and frames finish out of order.
//
// Parameters:
//   ms         double, ms, base time per frame (default 1)
//   jitter_ms  double, ms, extra time drawn uniformly from [0, jitter_ms] per frame (default 0)
//   mode       string, spin | sleep (default spin)
//   serial     bool, run one frame at a time in frame order (default false)
#pragma once

#include "engine/stage.h"

namespace graspflow::debug {

class BusyStage : public Stage {
 public:
  enum class Hold { Spin, Sleep };
  struct Settings {
    double ms = 1.0;
    double jitter_ms = 0.0;
    Hold mode = Hold::Spin;
    bool serial = false;
    static void declare(SettingList<Settings>& s);
  };
  static Contract contract();
  Status open(const Params& params) override;
  Status process(FrameContext& frame) override;

 private:
  Settings settings_;
};

}  // namespace graspflow::debug
