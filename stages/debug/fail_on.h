// debug.fail_on: passes its tick on, but fails on chosen frames, to exercise error policies.
//
// Parameters:
//   frames  string, comma-separated sequence numbers to fail on, e.g. "3,7" (default "")
//   every   int, also fail on every frame whose sequence number is a multiple of it; 0 for
//           none (default 0)
#pragma once

#include <cstdint>
#include <set>
#include <string>

#include "engine/stage.h"

namespace graspflow::debug {

class FailOnStage : public Stage {
 public:
  static Contract contract();
  Status open(const Params& params) override;
  Status process(FrameContext& frame) override;

  struct Settings {
    std::string frames;
    int64_t every = 0;
    static void declare(SettingList<Settings>& s);
    /// `frames` as sequence numbers, or why it is not a list of them.
    Result<std::set<uint64_t>> frame_set() const;
  };

 private:
  std::set<uint64_t> frames_;
  int64_t every_ = 0;
};

}  // namespace graspflow::debug
