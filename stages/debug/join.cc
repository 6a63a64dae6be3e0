#include "stages/debug/join.h"

#include <string>

#include "engine/registry.h"
#include "stages/debug/tick.h"

namespace graspflow::debug {

namespace {
const std::string& port(int i) {
  static const std::string names[JoinStage::kInputs] = {"in1", "in2", "in3", "in4", "in5", "in6", "in7", "in8"};
  return names[i];
}
}  // namespace

Contract JoinStage::contract() {
  Contract c("debug.join", "Joins up to eight ticks of one frame into one; fails a frame whose ticks differ");
  c.input<Tick>(port(0), "a tick");
  for (int i = 1; i < kInputs; ++i) c.optional_input<Tick>(port(i), "another tick of the same frame");
  c.output<Tick>("out", "in1's tick");
  return c;
}

Status JoinStage::process(FrameContext& frame) {
  const Tick& first = frame.in<Tick>(port(0));
  for (int i = 1; i < kInputs; ++i)
    if (const Tick* t = frame.in_optional<Tick>(port(i)); t && t->value != first.value)
      return Status::error(port(i) + " carries tick " + std::to_string(t->value) + ", in1 tick " +
                           std::to_string(first.value) + ": branches of different frames were joined");
  frame.out("out", first);
  return Status::ok();
}

}  // namespace graspflow::debug

GRASPFLOW_REGISTER_STAGE(graspflow::debug::JoinStage)
