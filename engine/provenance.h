// Provenance: where a frame has been, across processes.
//
// A frame's record is its capture time and every stage call on it so far, each named by the
// process that ran it, all on one clock: microseconds since the Unix epoch (utime), the clock
// of every LCM header. The engine keeps the record for a graph that has a stage reading it
// (Contract::reads_provenance: publish.lcm, act.grasp), which stamps it into the messages it
// sends (header_t.provenance); a source that reads such a message (capture.lcm) continues the
// same record with FrameContext::continue_provenance, so the next process's calls are added
// to the first one's. Steady-clock times are carried onto utime by one anchor per run
// (UtimeAnchor): within a run they keep their spacing, whatever the wall clock does.
//
// One clock across processes assumes one host, or hosts whose clocks are synchronised (PTP,
// NTP) better than the time a message takes between them; docs/architecture.md,
// "Provenance", says what `graspflow trace` does when they are not.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/packet.h"

namespace graspflow {

/// One stage call on the frame.
struct StageCall {
  std::string process;  ///< "graspflow/GRAPH"
  std::string stage;
  int64_t start_utime = 0;
  int64_t end_utime = 0;
};

struct Provenance {
  int64_t capture_utime = 0;  ///< when the frame's first source made it; 0: not known
  std::string origin;         ///< the process whose source made it
  std::vector<StageCall> stages;  ///< in the order the calls ended
  /// When the message that brought the frame into this process was made (its header.utime,
  /// on the sender's clock); 0 for a frame made here. Not carried on: each hop has its own.
  int64_t sent_utime = 0;
};

/// Microseconds since the Unix epoch now.
inline int64_t utime_now() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

/// Steady-clock times as utime, by the two clocks read once together.
class UtimeAnchor {
 public:
  UtimeAnchor() : steady_(Clock::now()), utime_(utime_now()) {}
  int64_t utime(Clock::time_point t) const {
    return utime_ + std::chrono::duration_cast<std::chrono::microseconds>(t - steady_).count();
  }
  Clock::time_point steady() const { return steady_; }
  int64_t utime() const { return utime_; }

 private:
  Clock::time_point steady_;
  int64_t utime_;
};

}  // namespace graspflow
