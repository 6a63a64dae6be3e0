#include "stages/debug/counter.h"

#include "engine/registry.h"
#include "stages/debug/tick.h"

namespace graspflow::debug {

Contract CounterSource::contract() {
  Contract c("debug.counter", "A source of numbered ticks, as fast as possible or at a set rate");
  c.output<Tick>("out", "the tick: start + the number of ticks produced before it");
  c.settings<Settings>();
  return c;
}

void CounterSource::Settings::declare(SettingList<Settings>& s) {
  s.add(&Settings::frames, "frames", "frames", "ticks before the end of the stream; 0 for no end").at_least(0);
  s.add(&Settings::rate, "rate", "frames/s", "pace of the ticks; 0 for as fast as admitted").range(0, 1e6);
  s.add(&Settings::start, "start", "", "value of the first tick").at_least(0);
}

Status CounterSource::open(const Params& params) {
  settings_ = read_settings<Settings>(params);
  pacer_ = SourcePacer(settings_.rate);
  return Status::ok();
}

Status CounterSource::process(FrameContext& frame) {
  if (settings_.frames > 0 && produced_ >= settings_.frames) {
    frame.end_of_stream();
    return Status::ok();
  }
  if (!pacer_.wait(frame)) {
    frame.end_of_stream();
    return Status::ok();
  }
  frame.out("out", Tick{static_cast<uint64_t>(settings_.start + produced_)});
  ++produced_;
  return Status::ok();
}

}  // namespace graspflow::debug

GRASPFLOW_REGISTER_STAGE(graspflow::debug::CounterSource)
