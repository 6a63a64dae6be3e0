// debug.counter: a source of numbered ticks, as fast as possible or at a set rate.
//
// Parameters:
//   frames  int, frames to produce before the end of the stream; 0 for no end (default 100)
//   rate    double, frames/s; 0 produces as fast as the pipeline admits (default 0)
//   start   int, the value of the first tick (default 0)
//
//   stages:
//     source: { type: debug.counter, params: { frames: 1000, rate: 30 } }
#pragma once

#include "engine/pacer.h"
#include "engine/stage.h"

namespace graspflow::debug {

class CounterSource : public Stage {
 public:
  static Contract contract();
  Status open(const Params& params) override;
  Status process(FrameContext& frame) override;

  struct Settings {
    int64_t frames = 100;
    double rate = 0;
    int64_t start = 0;
    static void declare(SettingList<Settings>& s);
  };

 private:
  Settings settings_;
  SourcePacer pacer_;
  int64_t produced_ = 0;
};

}  // namespace graspflow::debug
