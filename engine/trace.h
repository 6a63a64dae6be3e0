// Traces: one slice per stage per frame, for Perfetto or chrome://tracing.
//
// Written as Chrome trace-event JSON (write_trace_file): one track per worker thread plus one
// for the source, each slice named by the stage and carrying the frame's numbers
// (`frame`, the engine's; `source_seq`, the frame's name outside the process, header_t.seq).
// The number of slices kept is bounded; a trace that reaches the bound says so in its
// metadata.
//
// The metadata also holds the process's name and the utime (microseconds since the Unix
// epoch) of the trace's time 0, so that `graspflow trace` can put the traces of several
// processes, the drivers' included, on one clock (cli/trace.cc, docs/architecture.md,
// "Provenance").
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "engine/packet.h"
#include "engine/provenance.h"

namespace graspflow {

/// One slice as a trace file holds it: microseconds from the trace's time 0.
struct TraceSlice {
  std::string name;
  int track = 0;  ///< the index into the file's track names
  double ts_us = 0;
  double dur_us = 0;
  uint64_t frame = 0;       ///< the engine's frame number, or a driver's command number
  uint64_t source_seq = 0;  ///< the frame's number outside the process (header_t.seq)
  std::string from;         ///< the process the frame came from, when a message brought it
  int64_t sent_utime = 0;   ///< and when that message was made, on the sender's clock
};

/// Writes the trace file; false when it cannot be written.
bool write_trace_file(const std::string& path, const std::string& process, int64_t origin_utime,
                      const std::vector<std::string>& track_names, const std::vector<TraceSlice>& slices,
                      uint64_t slices_dropped);

class TraceRecorder {
 public:
  static constexpr int kSourceTrack = -1;

  /// `origin_utime`: `origin` on the utime clock; `process`: "graspflow/GRAPH".
  TraceRecorder(Clock::time_point origin, int64_t origin_utime, std::string process,
                size_t max_slices = 2'000'000)
      : origin_(origin), origin_utime_(origin_utime), process_(std::move(process)), max_slices_(max_slices) {}

  /// Not thread-safe: the engine calls it under its own lock. `arrived`: for a source that
  /// read its frame from the bus, the frame's provenance (who sent it, and when).
  void slice(int stage, uint64_t seq, uint64_t source_seq, int track, Clock::time_point begin,
             Clock::time_point end, const Provenance* arrived = nullptr);

  /// Writes the trace; false when the file cannot be written.
  bool write(const std::string& path, const std::vector<std::string>& stage_names, int workers) const;
  size_t slices() const { return slices_.size(); }
  bool truncated() const { return dropped_ > 0; }

 private:
  struct Slice {
    int stage;
    int track;
    uint64_t seq;
    uint64_t source_seq;
    int64_t begin_ns;
    int64_t dur_ns;
    int from;  // index into froms_; -1: none
    int64_t sent_utime;
  };
  Clock::time_point origin_;
  int64_t origin_utime_;
  std::string process_;
  size_t max_slices_;
  std::vector<Slice> slices_;
  std::vector<std::string> froms_;
  uint64_t dropped_ = 0;
};

}  // namespace graspflow
