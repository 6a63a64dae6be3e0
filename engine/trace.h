// TraceRecorder: one slice per stage per frame, for Perfetto or chrome://tracing.
//
// Written as Chrome trace-event JSON: one track per worker thread plus one for the source
// thread, each slice named by the stage and carrying the frame's sequence number. The number of
// slices kept is bounded; a trace that reaches the bound says so in its metadata.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "engine/packet.h"

namespace graspflow {

class TraceRecorder {
 public:
  static constexpr int kSourceTrack = -1;

  TraceRecorder(Clock::time_point origin, size_t max_slices = 2'000'000)
      : origin_(origin), max_slices_(max_slices) {}

  /// Not thread-safe: the engine calls it under its own lock.
  void slice(int stage, uint64_t seq, int track, Clock::time_point begin, Clock::time_point end);

  /// Writes the trace; false when the file cannot be written.
  bool write(const std::string& path, const std::vector<std::string>& stage_names, int workers) const;
  size_t slices() const { return slices_.size(); }
  bool truncated() const { return dropped_ > 0; }

 private:
  struct Slice {
    int stage;
    int track;
    uint64_t seq;
    int64_t begin_ns;
    int64_t dur_ns;
  };
  Clock::time_point origin_;
  size_t max_slices_;
  std::vector<Slice> slices_;
  uint64_t dropped_ = 0;
};

}  // namespace graspflow
