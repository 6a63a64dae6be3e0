#include "stages/debug/busy.h"

#include <thread>

#include "engine/registry.h"
#include "stages/debug/tick.h"

namespace graspflow::debug {

namespace {

/// splitmix64: a fixed, well-mixed function of the sequence number.
uint64_t mix(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

}  // namespace

Contract BusyStage::contract() {
  Contract c("debug.busy", "Holds a worker for a set time per frame, then passes its tick on");
  c.input<Tick>("in", "the tick to pass on");
  c.output<Tick>("out", "the same tick");
  c.param_double("ms", 1.0, "ms", "base time each frame holds the worker").range(0, 60000);
  c.param_double("jitter_ms", 0.0, "ms", "extra time, uniform in [0, jitter_ms], fixed per frame")
      .range(0, 60000);
  c.param_string("mode", "spin", "", "spin burns the CPU; sleep only holds the worker")
      .one_of({"spin", "sleep"});
  c.param_bool("serial", false, "", "run one frame at a time, in frame order");
  c.serial_when("serial");
  return c;
}

Status BusyStage::open(const Params& params) {
  ms_ = params.get_double("ms");
  jitter_ms_ = params.get_double("jitter_ms");
  spin_ = params.get_string("mode") == "spin";
  return Status::ok();
}

Status BusyStage::process(FrameContext& frame) {
  const double unit = static_cast<double>(mix(frame.seq()) >> 11) / static_cast<double>(1ull << 53);
  const auto hold = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double, std::milli>(ms_ + jitter_ms_ * unit));
  const auto until = Clock::now() + hold;
  if (spin_) {
    while (Clock::now() < until) {
    }
  } else {
    std::this_thread::sleep_until(until);
  }
  frame.out("out", frame.in<Tick>("in"));
  return Status::ok();
}

}  // namespace graspflow::debug

GRASPFLOW_REGISTER_STAGE(graspflow::debug::BusyStage)
