#include "engine/trace.h"

#include <fstream>

#include <nlohmann/json.hpp>

namespace graspflow {

void TraceRecorder::slice(int stage, uint64_t seq, int track, Clock::time_point begin,
                          Clock::time_point end) {
  if (slices_.size() >= max_slices_) {
    ++dropped_;
    return;
  }
  const auto ns = [this](Clock::time_point t) {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(t - origin_).count();
  };
  slices_.push_back({stage, track, seq, ns(begin), ns(end) - ns(begin)});
}

bool TraceRecorder::write(const std::string& path, const std::vector<std::string>& stage_names,
                          int workers) const {
  // Track ids: 0 is the source thread, 1..workers the pool's workers.
  nlohmann::json events = nlohmann::json::array();
  events.push_back({{"name", "process_name"}, {"ph", "M"}, {"pid", 1}, {"args", {{"name", "graspflow"}}}});
  events.push_back({{"name", "thread_name"}, {"ph", "M"}, {"pid", 1}, {"tid", 0}, {"args", {{"name", "source"}}}});
  for (int w = 0; w < workers; ++w)
    events.push_back({{"name", "thread_name"},
                      {"ph", "M"},
                      {"pid", 1},
                      {"tid", w + 1},
                      {"args", {{"name", "worker " + std::to_string(w)}}}});
  for (const Slice& s : slices_) {
    events.push_back({{"name", stage_names[s.stage]},
                      {"cat", "stage"},
                      {"ph", "X"},
                      {"pid", 1},
                      {"tid", s.track + 1},
                      {"ts", static_cast<double>(s.begin_ns) / 1e3},
                      {"dur", static_cast<double>(s.dur_ns) / 1e3},
                      {"args", {{"frame", s.seq}}}});
  }
  nlohmann::json doc = {{"traceEvents", events},
                        {"displayTimeUnit", "ms"},
                        {"metadata", {{"slices_dropped", dropped_}}}};
  std::ofstream out(path);
  if (!out) return false;
  out << doc.dump() << "\n";
  return static_cast<bool>(out);
}

}  // namespace graspflow
