// debug.check_order: a sink that fails a frame that arrives out of order.
//
// Serial, so it sees frames one at a time; it fails a frame whose sequence number is not
// above the last one it saw, or whose packet belongs to another frame (a broken join).
// With `consecutive` it also fails on a gap, for graphs that must not drop; with
// `numbered_ticks`, on a tick whose value is not its frame's source number (a debug.counter's
// tick carried across the parts of a split graph must stay with its own frame).
#pragma once

#include <cstdint>
#include <optional>

#include "engine/stage.h"

namespace graspflow::debug {

class CheckOrderSink : public Stage {
 public:
  static Contract contract();
  Status open(const Params& params) override;
  Status process(FrameContext& frame) override;

  struct Settings {
    bool consecutive = false;
    bool numbered_ticks = false;
    static void declare(SettingList<Settings>& s);
  };

 private:
  Settings settings_;
  std::optional<uint64_t> last_;
};

}  // namespace graspflow::debug
