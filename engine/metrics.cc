#include "engine/metrics.h"

#include <algorithm>
#include <bit>

namespace graspflow {

int LatencyHistogram::bucket_of(uint64_t ns) {
  if (ns < kLinear) return static_cast<int>(ns);
  const int exponent = 63 - std::countl_zero(ns);  // >= 6
  const int sub = static_cast<int>((ns >> (exponent - kSubBits)) & ((1 << kSubBits) - 1));
  return kLinear + (exponent - 6) * (1 << kSubBits) + sub;
}

uint64_t LatencyHistogram::bucket_floor(int bucket) {
  if (bucket < kLinear) return static_cast<uint64_t>(bucket);
  const int exponent = 6 + (bucket - kLinear) / (1 << kSubBits);
  const uint64_t sub = static_cast<uint64_t>((bucket - kLinear) % (1 << kSubBits));
  return (uint64_t{1} << exponent) | (sub << (exponent - kSubBits));
}

void LatencyHistogram::record(uint64_t ns) {
  ++counts_[bucket_of(ns)];
  ++count_;
  sum_ += ns;
  max_ = std::max(max_, ns);
}

void LatencyHistogram::merge(const LatencyHistogram& other) {
  for (int b = 0; b < kBuckets; ++b) counts_[b] += other.counts_[b];
  count_ += other.count_;
  sum_ += other.sum_;
  max_ = std::max(max_, other.max_);
}

uint64_t LatencyHistogram::quantile_ns(double q) const {
  if (count_ == 0) return 0;
  const uint64_t rank = std::max<uint64_t>(1, static_cast<uint64_t>(q * static_cast<double>(count_) + 0.5));
  uint64_t seen = 0;
  for (int b = 0; b < kBuckets; ++b) {
    seen += counts_[b];
    if (seen >= rank) {
      // The middle of the bucket, never above the largest sample seen.
      const uint64_t lo = bucket_floor(b);
      const uint64_t hi = b + 1 < kBuckets ? bucket_floor(b + 1) : lo;
      return std::min(max_, lo + (hi - lo) / 2);
    }
  }
  return max_;
}

nlohmann::json LatencyHistogram::summary_ms() const {
  const auto ms = [](uint64_t ns) { return static_cast<double>(ns) / 1e6; };
  return {{"p50", ms(quantile_ns(0.50))},
          {"p95", ms(quantile_ns(0.95))},
          {"p99", ms(quantile_ns(0.99))},
          {"max", ms(max_)}};
}

uint64_t RunStats::frames_dropped() const {
  uint64_t n = 0;
  for (const auto& [reason, count] : dropped_by_reason) n += count;
  return n;
}

nlohmann::json RunStats::to_json() const {
  nlohmann::json j;
  j["graph"] = graph;
  j["depth"] = depth;
  j["workers"] = workers;
  j["mode"] = mode;
  j["open_seconds"] = open_seconds;
  j["wall_seconds"] = wall_seconds;
  j["started_utime"] = started_utime;
  j["finished_utime"] = finished_utime;
  j["frames_admitted"] = frames_admitted;
  j["frames_completed"] = frames_completed;
  j["frames_dropped"] = frames_dropped();
  j["frames_failed"] = frames_failed;
  j["dropped_by_reason"] = dropped_by_reason;
  j["in_flight_max"] = in_flight_max;
  j["frames_per_second"] = wall_seconds > 0 ? static_cast<double>(frames_completed) / wall_seconds : 0.0;
  j["frame_latency_ms"] = frame_latency.summary_ms();
  j["stages"] = nlohmann::json::object();
  for (size_t i = 0; i < stages.size(); ++i) {
    const StageStats& s = stages[i];
    j["stages"][stage_names[i]] = {{"frames", s.frames},
                                   {"skipped", s.skipped},
                                   {"superseded", s.superseded},
                                   {"failed", s.failed},
                                   {"busy_seconds", static_cast<double>(s.busy_ns) / 1e9},
                                   {"latency_ms", s.latency.summary_ms()}};
    if (cpu_time_measured) j["stages"][stage_names[i]]["cpu_seconds"] = static_cast<double>(s.cpu_ns) / 1e9;
    auto& carried = j["stages"][stage_names[i]]["outputs_carried"] = nlohmann::json::object();
    for (const OutputCount& o : s.outputs) carried[o.port] = o.carried;
  }
  j["edges"] = nlohmann::json::object();
  for (size_t i = 0; i < edges.size(); ++i)
    j["edges"][edge_names[i]] = {
        {"packets", edges[i].packets}, {"queue_max", edges[i].queue_max}, {"drops", edges[i].drops}};
  return j;
}

}  // namespace graspflow
