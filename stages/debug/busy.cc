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
  c.settings<Settings>();
  c.serial_when("serial");
  return c;
}

void BusyStage::Settings::declare(SettingList<Settings>& s) {
  s.add(&Settings::ms, "ms", "ms", "base time each frame holds the worker").range(0, 60000);
  s.add(&Settings::jitter_ms, "jitter_ms", "ms", "extra time, uniform in [0, jitter_ms], fixed per frame")
      .range(0, 60000);
  s.add_choice(&Settings::mode, "mode", "spin burns the CPU; sleep only holds the worker",
               {{"spin", Hold::Spin}, {"sleep", Hold::Sleep}});
  s.add(&Settings::serial, "serial", "", "run one frame at a time, in frame order");
}

Status BusyStage::open(const Params& params) {
  settings_ = read_settings<Settings>(params);
  return Status::ok();
}

Status BusyStage::process(FrameContext& frame) {
  const double unit = static_cast<double>(mix(frame.seq()) >> 11) / static_cast<double>(1ull << 53);
  const auto hold = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double, std::milli>(settings_.ms + settings_.jitter_ms * unit));
  const auto until = Clock::now() + hold;
  if (settings_.mode == Hold::Spin) {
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
