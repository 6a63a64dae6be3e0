#include "stages/debug/counter.h"

#include "engine/registry.h"
#include "stages/debug/tick.h"

namespace graspflow::debug {

Contract CounterSource::contract() {
  Contract c("debug.counter", "A source of numbered ticks, as fast as possible or at a set rate");
  c.output<Tick>("out", "the tick: start + the number of ticks produced before it");
  c.param_int("frames", 100, "frames", "ticks before the end of the stream; 0 for no end").at_least(0);
  c.param_double("rate", 0.0, "frames/s", "pace of the ticks; 0 for as fast as admitted").range(0, 1e6);
  c.param_int("start", 0, "", "value of the first tick").at_least(0);
  return c;
}

Status CounterSource::open(const Params& params) {
  frames_ = params.get_int("frames");
  pacer_ = SourcePacer(params.get_double("rate"));
  start_ = params.get_int("start");
  return Status::ok();
}

Status CounterSource::process(FrameContext& frame) {
  if (frames_ > 0 && produced_ >= frames_) {
    frame.end_of_stream();
    return Status::ok();
  }
  if (!pacer_.wait(frame)) {
    frame.end_of_stream();
    return Status::ok();
  }
  frame.out("out", Tick{static_cast<uint64_t>(start_ + produced_)});
  ++produced_;
  return Status::ok();
}

}  // namespace graspflow::debug

GRASPFLOW_REGISTER_STAGE(graspflow::debug::CounterSource)
