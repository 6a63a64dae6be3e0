#include "stages/debug/fail_on.h"

#include <charconv>

#include "engine/registry.h"
#include "stages/debug/tick.h"

namespace graspflow::debug {

Contract FailOnStage::contract() {
  Contract c("debug.fail_on", "Passes its tick on, but fails on chosen frames");
  c.input<Tick>("in", "the tick to pass on");
  c.output<Tick>("out", "the same tick, on frames that do not fail and are not silent");
  c.settings<Settings>();
  return c;
}

void FailOnStage::Settings::declare(SettingList<Settings>& s) {
  s.add(&Settings::frames, "frames", "", "comma-separated sequence numbers to fail on, e.g. \"3,7\"");
  s.add(&Settings::every, "every", "frames", "also fail on multiples of this sequence number; 0 for none")
      .at_least(0);
  s.add(&Settings::silent, "silent", "",
        "comma-separated sequence numbers on which the output carries nothing, without failing");
  s.rule([](const Settings& settings) { return parse_frames(settings.frames, "frames").status(); });
  s.rule([](const Settings& settings) { return parse_frames(settings.silent, "silent").status(); });
}

Result<std::set<uint64_t>> FailOnStage::Settings::parse_frames(const std::string& list, const std::string& name) {
  std::set<uint64_t> out;
  size_t at = 0;
  while (at < list.size()) {
    size_t comma = list.find(',', at);
    if (comma == std::string::npos) comma = list.size();
    std::string item = list.substr(at, comma - at);
    uint64_t seq = 0;
    auto [end, ec] = std::from_chars(item.data(), item.data() + item.size(), seq);
    if (ec != std::errc() || end != item.data() + item.size())
      return Status::error("parameter '" + name + "': '" + item + "' is not a sequence number");
    out.insert(seq);
    at = comma + 1;
  }
  return out;
}

Status FailOnStage::open(const Params& params) {
  const auto settings = read_settings<Settings>(params);
  auto frames = Settings::parse_frames(settings.frames, "frames");
  if (!frames) return frames.status();
  frames_ = std::move(*frames);
  auto silent = Settings::parse_frames(settings.silent, "silent");
  if (!silent) return silent.status();
  silent_ = std::move(*silent);
  every_ = settings.every;
  return Status::ok();
}

Status FailOnStage::process(FrameContext& frame) {
  const uint64_t seq = frame.seq();
  if (frames_.count(seq) || (every_ > 0 && seq % static_cast<uint64_t>(every_) == 0))
    return Status::error("failing on purpose");
  if (silent_.count(seq)) return Status::ok();
  frame.out("out", frame.in<Tick>("in"));
  return Status::ok();
}

}  // namespace graspflow::debug

GRASPFLOW_REGISTER_STAGE(graspflow::debug::FailOnStage)
