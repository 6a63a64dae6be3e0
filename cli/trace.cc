#include "cli/trace.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>
#include <optional>

#include <nlohmann/json.hpp>

#include "engine/diagnostics.h"

namespace graspflow::cli {

namespace {

using nlohmann::json;

/// One input file: its process, its time 0 on the utime clock, its slices as written.
struct ProcessTrace {
  std::string file;
  std::string process;
  std::string sent_as;  // the process's own name, as the frames it sends name it
  int64_t origin_utime = 0;
  json events;  // every event of the file
};

Result<ProcessTrace> read_trace(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Status::error(path + ": cannot be read");
  json doc = json::parse(in, nullptr, false);
  if (doc.is_discarded()) return Status::error(path + ": not JSON");
  if (!doc.contains("traceEvents") || !doc["traceEvents"].is_array())
    return Status::error(path + ": no traceEvents (not a Chrome trace)");
  const json meta = doc.value("metadata", json::object());
  if (!meta.contains("origin_utime") || !meta["origin_utime"].is_number_integer() || !meta.contains("process"))
    return Status::error(path + ": its metadata has no process and origin_utime (written by graspflow before "
                                "provenance? run it again)");
  ProcessTrace t;
  t.file = path;
  t.process = meta["process"].get<std::string>();
  t.origin_utime = meta["origin_utime"].get<int64_t>();
  t.events = std::move(doc["traceEvents"]);
  return t;
}

/// Where one frame was in one process: when its first slice there ended (a source's call ends
/// when its frame is made, one reading the bus when the message came; a driver's `check` when
/// it accepted the command: the frame's arrival), and every slice it had.
struct Visit {
  double arrived = 0;
  int first_tid = 0;
  std::string from;  // the process that sent it here, when its slices say
  double sent = 0;   // when that process made the message, on the merged clock
  std::vector<std::pair<double, double>> slices;  // start, end; merged clock, us
  std::vector<int> tids;
};

std::string frames_word(size_t n) { return std::to_string(n) + (n == 1 ? " frame" : " frames"); }

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

}  // namespace

int trace(const TraceCommand& command) {
  std::vector<ProcessTrace> traces;
  for (const auto& path : command.inputs) {
    auto t = read_trace(path);
    if (!t) {
      std::fprintf(stderr, "graspflow trace: %s\n", t.message().c_str());
      return 2;
    }
    traces.push_back(std::move(*t));
  }
  if (traces.empty()) {
    std::fprintf(stderr, "graspflow trace: no trace files given\n");
    return 2;
  }
  int64_t zero = traces[0].origin_utime;
  for (const auto& t : traces) zero = std::min(zero, t.origin_utime);

  // Each file becomes a process of its own (pid 1, 2, ...), shifted onto the earliest file's
  // time 0; a process name seen twice gets its file's number.
  json events = json::array();
  std::map<std::string, int> names;
  // Per frame (source_seq), per process: the slices it had there.
  std::map<uint64_t, std::map<int, Visit>> frames;
  size_t slices = 0;
  for (size_t i = 0; i < traces.size(); ++i) {
    const int pid = static_cast<int>(i) + 1;
    ProcessTrace& t = traces[i];
    t.sent_as = t.process;
    std::string name = t.process;
    if (names[t.process]++ > 0) name += " (" + t.file + ")";
    t.process = name;
    const double shift = static_cast<double>(t.origin_utime - zero);
    for (json e : t.events) {
      e["pid"] = pid;
      if (e.value("ph", "") == "M" && e.value("name", "") == "process_name") e["args"]["name"] = name;
      if (e.contains("ts")) e["ts"] = e["ts"].get<double>() + shift;
      if (e.value("ph", "") == "X" && e.contains("args") && e["args"].contains("source_seq")) {
        ++slices;
        const uint64_t frame = e["args"]["source_seq"].get<uint64_t>();
        const double ts = e["ts"].get<double>(), end = ts + e.value("dur", 0.0);
        Visit& v = frames[frame][pid];
        if (v.slices.empty() || end < v.arrived) {
          v.arrived = end;
          v.first_tid = e.value("tid", 0);
        }
        if (e["args"].contains("from") && v.from.empty()) {
          v.from = e["args"]["from"].get<std::string>();
          v.sent = static_cast<double>(e["args"].value("sent_utime", int64_t{0}) - zero);
        }
        v.slices.push_back({ts, end});
        v.tids.push_back(e.value("tid", 0));
      }
      events.push_back(std::move(e));
    }
  }

  // A frame's hops: each process that says which one sent it the frame, and when that one
  // made the message (its source read it from the bus with a provenance, a driver took a
  // command) gets an arrow from the sender's slice that had last begun by then to its arrival;
  // and a gap, from the message's making to the arrival (encoding, the way, the wait in the
  // receiver's queue, decoding), the one on the sender's clock, the other on the receiver's.
  // A gap below zero means the two clocks disagree by more than that (the frame arrived before
  // it left): the timeline cannot be trusted to that much. A process that made the frame
  // itself names no sender.
  struct Hop {
    std::vector<double> gaps;
  };
  std::map<std::pair<int, int>, Hop> hops;
  int64_t flow_id = 1;
  // An arrow's ends lie just inside their slices, which Perfetto binds them to.
  constexpr double kInside = 0.001;
  for (auto& [frame, visits] : frames) {
    for (auto& [to, visit] : visits) {
      if (visit.from.empty()) continue;
      int from = -1;
      for (const auto& [pid, v] : visits)
        if (pid != to && traces[pid - 1].sent_as == visit.from) from = pid;
      if (from < 0) continue;  // the sender's trace is not among these
      const Visit& a = visits[from];
      const double arrival = visit.arrived;
      // The sending slice: the latest of `from` that had begun when it made the message (a
      // message sent between frames, by a stage's tick: the last before).
      size_t sent = 0;
      for (size_t j = 1; j < a.slices.size(); ++j) {
        const bool began = a.slices[j].first <= visit.sent, best_began = a.slices[sent].first <= visit.sent;
        if (began ? !best_began || a.slices[j].first >= a.slices[sent].first
                  : !best_began && a.slices[j].first < a.slices[sent].first)
          sent = j;
      }
      hops[{from, to}].gaps.push_back(arrival - visit.sent);
      events.push_back({{"name", "frame " + std::to_string(frame)}, {"cat", "hop"}, {"ph", "s"},
                        {"id", flow_id}, {"pid", from}, {"tid", a.tids[sent]},
                        {"ts", std::max(a.slices[sent].first, std::min(a.slices[sent].second, visit.sent) - kInside)}});
      events.push_back({{"name", "frame " + std::to_string(frame)}, {"cat", "hop"}, {"ph", "f"}, {"bp", "e"},
                        {"id", flow_id}, {"pid", to}, {"tid", visit.first_tid}, {"ts", arrival - kInside}});
      ++flow_id;
    }
  }

  json processes = json::array();
  for (const auto& t : traces)
    processes.push_back({{"process", t.process}, {"file", t.file}, {"origin_utime", t.origin_utime}});
  json hop_list = json::array();
  bool skewed = false;
  std::printf("%zu processes, %zu slices, %s on one clock (time 0: utime %lld)\n", traces.size(), slices,
              frames_word(frames.size()).c_str(), static_cast<long long>(zero));
  for (auto& [key, hop] : hops) {
    const auto [lo, hi] = std::minmax_element(hop.gaps.begin(), hop.gaps.end());
    const double min_gap = *lo, max_gap = *hi, med = median(hop.gaps);
    const std::string& from = traces[key.first - 1].process;
    const std::string& to = traces[key.second - 1].process;
    std::printf("hop %s -> %s: %s, gap min %.0f us, median %.0f us, max %.0f us\n", from.c_str(), to.c_str(),
                frames_word(hop.gaps.size()).c_str(), min_gap, med, max_gap);
    if (min_gap < 0) {
      skewed = true;
      const auto early = std::count_if(hop.gaps.begin(), hop.gaps.end(), [](double g) { return g < 0; });
      std::printf("  %s arrived before leaving: the clocks of these two processes disagree by at least %.0f us "
                  "(docs/architecture.md, \"Provenance\")\n",
                  frames_word(static_cast<size_t>(early)).c_str(), -min_gap);
    }
    hop_list.push_back({{"from", from}, {"to", to}, {"frames", hop.gaps.size()}, {"gap_min_us", min_gap},
                        {"gap_median_us", med}, {"gap_max_us", max_gap}});
  }
  if (hops.empty())
    std::printf("no frame of one of these traces arrived in another: nothing links them (does one read what another sends?)\n");

  json doc = {{"traceEvents", events},
              {"displayTimeUnit", "ms"},
              {"metadata", {{"origin_utime", zero}, {"processes", processes}, {"hops", hop_list}, {"clock_skew_seen", skewed}}}};
  std::ofstream out(command.out);
  if (!out || !(out << doc.dump() << "\n")) {
    std::fprintf(stderr, "graspflow trace: cannot write %s\n", command.out.c_str());
    return 1;
  }
  std::printf("wrote %s (open it in https://ui.perfetto.dev)\n", command.out.c_str());
  return hops.empty() || skewed ? 1 : 0;
}

}  // namespace graspflow::cli
