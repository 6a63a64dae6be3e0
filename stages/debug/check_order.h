// debug.check_order: a sink that fails a frame that arrives out of order.
//
// Serial, so it sees frames one at a time; it fails a frame whose sequence number is not
// above the last one it saw, or whose packet belongs to another frame (a broken join).
// With `consecutive` it also fails on a gap, for graphs that must not drop.
//
// Parameters:
//   consecutive  bool, fail when a sequence number is skipped (default false)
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
    static void declare(SettingList<Settings>& s);
  };

 private:
  Settings settings_;
  std::optional<uint64_t> last_;
};

}  // namespace graspflow::debug
