#include "engine/trace.h"

#include <algorithm>
#include <fstream>

#include <nlohmann/json.hpp>

namespace graspflow {

bool write_trace_file(const std::string& path, const std::string& process, int64_t origin_utime,
                      const std::vector<std::string>& track_names, const std::vector<TraceSlice>& slices,
                      uint64_t slices_dropped) {
  nlohmann::json events = nlohmann::json::array();
  events.push_back({{"name", "process_name"}, {"ph", "M"}, {"pid", 1}, {"args", {{"name", process}}}});
  for (size_t t = 0; t < track_names.size(); ++t)
    events.push_back(
        {{"name", "thread_name"}, {"ph", "M"}, {"pid", 1}, {"tid", t}, {"args", {{"name", track_names[t]}}}});
  for (const TraceSlice& s : slices)
    events.push_back({{"name", s.name},
                      {"cat", "stage"},
                      {"ph", "X"},
                      {"pid", 1},
                      {"tid", s.track},
                      {"ts", s.ts_us},
                      {"dur", s.dur_us},
                      {"args", s.from.empty() ? nlohmann::json{{"frame", s.frame}, {"source_seq", s.source_seq}}
                                              : nlohmann::json{{"frame", s.frame},
                                                               {"source_seq", s.source_seq},
                                                               {"from", s.from},
                                                               {"sent_utime", s.sent_utime}}}});
  nlohmann::json doc = {
      {"traceEvents", events},
      {"displayTimeUnit", "ms"},
      {"metadata", {{"slices_dropped", slices_dropped}, {"process", process}, {"origin_utime", origin_utime}}}};
  std::ofstream out(path);
  if (!out) return false;
  out << doc.dump() << "\n";
  return static_cast<bool>(out);
}

void TraceRecorder::slice(int stage, uint64_t seq, uint64_t source_seq, int track, Clock::time_point begin,
                          Clock::time_point end, const Provenance* arrived) {
  if (slices_.size() >= max_slices_) {
    ++dropped_;
    return;
  }
  const auto ns = [this](Clock::time_point t) {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(t - origin_).count();
  };
  int from_index = -1;
  if (arrived && !arrived->stages.empty()) {
    const std::string& from = arrived->stages.back().process;
    const auto known = std::find(froms_.begin(), froms_.end(), from);
    from_index = static_cast<int>(known - froms_.begin());
    if (known == froms_.end()) froms_.push_back(from);
  }
  slices_.push_back({stage, track, seq, source_seq, ns(begin), ns(end) - ns(begin), from_index,
                     from_index >= 0 ? arrived->sent_utime : 0});
}

bool TraceRecorder::write(const std::string& path, const std::vector<std::string>& stage_names, int workers) const {
  // Tracks: 0 is the source (offline its calls run on the workers, in turn), 1..workers the
  // pool's workers.
  std::vector<std::string> tracks = {"source"};
  for (int w = 0; w < workers; ++w) tracks.push_back("worker " + std::to_string(w));
  std::vector<TraceSlice> out;
  out.reserve(slices_.size());
  for (const Slice& s : slices_)
    out.push_back({stage_names[s.stage], s.track + 1, static_cast<double>(s.begin_ns) / 1e3,
                   static_cast<double>(s.dur_ns) / 1e3, s.seq, s.source_seq,
                   s.from >= 0 ? froms_[s.from] : std::string(), s.sent_utime});
  return write_trace_file(path, process_, origin_utime_, tracks, out, dropped_);
}

}  // namespace graspflow
