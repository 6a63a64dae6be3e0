// debug.fail_on: passes its tick on, but fails on chosen frames, to exercise error policies, or
// stays silent on chosen ones (its output carries nothing, as a detector that found nothing).
//
// Parameters:
//   frames  string, comma-separated sequence numbers to fail on, e.g. "3,7" (default "")
//   every   int, also fail on every frame whose sequence number is a multiple of it; 0 for
//           none (default 0)
//   silent  string, comma-separated sequence numbers on which the output carries nothing, the
//           call succeeding (default "")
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
    std::string silent;
    /// A list of sequence numbers (the parameter `name`), or why it is not one.
    static Result<std::set<uint64_t>> parse_frames(const std::string& list, const std::string& name);
  };

 private:
  std::set<uint64_t> frames_;
  std::set<uint64_t> silent_;
  int64_t every_ = 0;
};

}  // namespace graspflow::debug
