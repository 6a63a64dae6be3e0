#include "stages/debug/fail_on.h"

#include <charconv>

#include "engine/registry.h"
#include "stages/debug/tick.h"

namespace graspflow::debug {

Contract FailOnStage::contract() {
  Contract c("debug.fail_on", "Passes its tick on, but fails on chosen frames");
  c.input<Tick>("in", "the tick to pass on");
  c.output<Tick>("out", "the same tick, on frames that do not fail");
  c.settings<Settings>();
  return c;
}

void FailOnStage::Settings::declare(SettingList<Settings>& s) {
  s.add(&Settings::frames, "frames", "", "comma-separated sequence numbers to fail on, e.g. \"3,7\"");
  s.add(&Settings::every, "every", "frames", "also fail on multiples of this sequence number; 0 for none")
      .at_least(0);
  s.rule([](const Settings& settings) { return settings.frame_set().status(); });
}

Result<std::set<uint64_t>> FailOnStage::Settings::frame_set() const {
  std::set<uint64_t> out;
  const std::string& list = frames;
  size_t at = 0;
  while (at < list.size()) {
    size_t comma = list.find(',', at);
    if (comma == std::string::npos) comma = list.size();
    std::string item = list.substr(at, comma - at);
    uint64_t seq = 0;
    auto [end, ec] = std::from_chars(item.data(), item.data() + item.size(), seq);
    if (ec != std::errc() || end != item.data() + item.size())
      return Status::error("parameter 'frames': '" + item + "' is not a sequence number");
    out.insert(seq);
    at = comma + 1;
  }
  return out;
}

Status FailOnStage::open(const Params& params) {
  const auto settings = read_settings<Settings>(params);
  auto frames = settings.frame_set();
  if (!frames) return frames.status();
  frames_ = std::move(*frames);
  every_ = settings.every;
  return Status::ok();
}

Status FailOnStage::process(FrameContext& frame) {
  const uint64_t seq = frame.seq();
  if (frames_.count(seq) || (every_ > 0 && seq % static_cast<uint64_t>(every_) == 0))
    return Status::error("failing on purpose");
  frame.out("out", frame.in<Tick>("in"));
  return Status::ok();
}

}  // namespace graspflow::debug

GRASPFLOW_REGISTER_STAGE(graspflow::debug::FailOnStage)
