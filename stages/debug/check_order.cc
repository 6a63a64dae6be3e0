#include "stages/debug/check_order.h"

#include "engine/registry.h"
#include "stages/debug/tick.h"

namespace graspflow::debug {

Contract CheckOrderSink::contract() {
  Contract c("debug.check_order", "A sink that fails a frame that arrives out of order");
  c.input_any("in", "any packet");
  c.settings<Settings>();
  c.serial();
  return c;
}

void CheckOrderSink::Settings::declare(SettingList<Settings>& s) {
  s.add(&Settings::consecutive, "consecutive", "", "also fail when a sequence number is skipped");
  s.add(&Settings::numbered_ticks, "numbered_ticks", "",
        "also fail when a tick's value is not its frame's source number (debug.counter from 0, across processes)");
}

Status CheckOrderSink::open(const Params& params) {
  settings_ = read_settings<Settings>(params);
  return Status::ok();
}

Status CheckOrderSink::process(FrameContext& frame) {
  const uint64_t seq = frame.seq();
  if (frame.packet("in").seq() != seq)
    return Status::error("packet of frame " + std::to_string(frame.packet("in").seq()) +
                         " delivered with frame " + std::to_string(seq));
  if (last_ && seq <= *last_)
    return Status::error("frame " + std::to_string(seq) + " arrived after frame " + std::to_string(*last_));
  if (settings_.consecutive && last_ && seq != *last_ + 1)
    return Status::error("frame " + std::to_string(seq) + " follows frame " + std::to_string(*last_) +
                         ": frames in between are missing");
  if (settings_.numbered_ticks) {
    const Packet& in = frame.packet("in");
    if (in.type() != typeid(Tick)) return Status::error("numbered_ticks: the input is not a tick");
    if (in.get<Tick>().value != frame.source_seq())
      return Status::error("tick " + std::to_string(in.get<Tick>().value) + " arrived with frame " +
                           std::to_string(frame.source_seq()));
  }
  last_ = seq;
  return Status::ok();
}

}  // namespace graspflow::debug

GRASPFLOW_REGISTER_STAGE(graspflow::debug::CheckOrderSink)
