// towel_bench: graphs/towel_corners.yaml on the rendered towel at 1632x1224 (2 Mpx), 2 workers,
// depths 1 to 8 in one run: frames/s, the speedup over depth 1, each stage's CPU time per frame,
// and the two-core bound (2 cores / the summed stage CPU time per frame) with the fraction
// reached. CPU time, not wall time: a stage's wall time also counts the time its thread waited
// for a core (in real time the source has a thread of its own beside the two workers).
//
// Then real time at depth 4: the source paced at a camera's rate, from below the offline
// throughput to above it; the frames dropped at admission, the latency, and the highest rate
// with no drop.
//
//   towel_bench [--repeats N] [--views N] [--json FILE] [--markdown FILE]
#include <cstring>
#include <fstream>
#include <map>

#include <nlohmann/json.hpp>

#include "bench/measure.h"
#include "engine/allocator.h"
#include "engine/scheduler.h"

using namespace graspflow;

// The main job draws its corners into out/towel_corners/ by default; a benchmark measures the
// detector, not PNG writing.
const std::string kNoPictures = "corners.debug_dir=";

int main(int argc, char** argv) {
  keep_freed_memory();  // as graspflow itself does
  int repeats = 3, views = 48;
  std::string json_path, markdown_path, graph_path = std::string(GRASPFLOW_SOURCE_DIR) + "/graphs/towel_corners.yaml";
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--repeats") && i + 1 < argc) repeats = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--views") && i + 1 < argc) views = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--json") && i + 1 < argc) json_path = argv[++i];
    else if (!std::strcmp(argv[i], "--markdown") && i + 1 < argc) markdown_path = argv[++i];
    else {
      std::fprintf(stderr, "usage: towel_bench [--repeats N] [--views N] [--json FILE] [--markdown FILE]\n");
      return 2;
    }
  }
  nlohmann::json out;
  std::string md = "### towel_corners.yaml at 1632x1224, 2 workers, " + std::to_string(views) + " views per run\n\n";
  md += "| depth | frames/s (median) | min | max | speedup | stage CPU time per frame (ms) | of the two-core bound |\n";
  md += "|---:|---:|---:|---:|---:|---:|---:|\n";
  std::map<std::string, std::vector<double>> stage_ms;  // depth 4 only
  std::vector<std::string> names;
  double depth1 = 0;
  char line[512];
  for (int depth : {1, 2, 3, 4, 6, 8}) {
    Overrides o;
    o.sets = {"pipeline.depth=" + std::to_string(depth), kNoPictures, "capture.views=" + std::to_string(views)};
    const Graph g = bench::load_or_exit(graph_path, o, false);
    std::vector<double> fps, busy_ms, fraction;
    for (int r = 0; r < repeats; ++r) {
      RunOptions options;
      options.cpu_time = true;
      Scheduler s(g, options);
      RunResult result = s.run();
      if (!result.status.is_ok()) {
        std::fprintf(stderr, "towel_bench: %s\n", result.status.message().c_str());
        return 1;
      }
      const double frames = static_cast<double>(result.stats.frames_completed);
      double busy = 0;
      names = result.stats.stage_names;
      for (size_t i = 0; i < result.stats.stages.size(); ++i) {
        const double ms = static_cast<double>(result.stats.stages[i].cpu_ns) / 1e6 / frames;
        busy += ms;
        if (depth == 4) stage_ms[names[i]].push_back(ms);
      }
      fps.push_back(frames / result.stats.wall_seconds);
      busy_ms.push_back(busy);
      fraction.push_back(fps.back() / (2000.0 / busy));
    }
    const bench::Spread f = bench::spread(fps);
    if (depth == 1) depth1 = f.median;
    const double work = bench::spread(busy_ms).median, reached = bench::spread(fraction).median;
    out["throughput"].push_back({{"depth", depth}, {"fps_median", f.median}, {"fps_min", f.min}, {"fps_max", f.max},
                                 {"stage_ms_per_frame", work}, {"bound_fraction", reached}});
    std::snprintf(line, sizeof line, "| %d | %.2f | %.2f | %.2f | %.2fx | %.0f | %.2f |\n", depth, f.median, f.min, f.max,
                  f.median / depth1, work, reached);
    md += line;
    std::fprintf(stderr, "depth %d: %.2f frames/s, %.0f ms of stage work per frame\n", depth, f.median, work);
  }
  // --- Real time -----------------------------------------------------------------------------
  // --- Depth 1 with nothing made ahead ----------------------------------------------------
  // With the default prefetch the source renders the next frames while the one admitted frame
  // is processed, so depth 1 already uses more than one core. Without it, depth 1 is one frame
  // at a time, source included: the plain sequential baseline.
  {
    Diagnostics d;
    GraphFile f = read_graph_file(graph_path, d);
    Overrides o;
    o.sets = {"pipeline.depth=1", "pipeline.prefetch=0", kNoPictures, "capture.views=" + std::to_string(views)};
    apply_overrides(f, o, d);
    auto g = build_graph(f, StageRegistry::global(), d);
    if (!g) {
      std::fprintf(stderr, "%s", d.str().c_str());
      return 1;
    }
    std::vector<double> fps;
    for (int r = 0; r < repeats; ++r) {
      Scheduler s(*g, {});
      RunResult result = s.run();
      if (!result.status.is_ok()) return 1;
      fps.push_back(static_cast<double>(result.stats.frames_completed) / result.stats.wall_seconds);
    }
    const bench::Spread f1 = bench::spread(fps);
    double depth4 = 0;
    for (const auto& row : out["throughput"])
      if (row["depth"] == 4) depth4 = row["fps_median"];
    out["depth1_prefetch0"] = {{"fps_median", f1.median}, {"fps_min", f1.min}, {"fps_max", f1.max},
                               {"depth4_speedup", depth4 / f1.median}};
    std::snprintf(line, sizeof line,
                  "\nDepth 1 with `prefetch: 0` (one frame at a time, the source's rendering included): %.2f "
                  "frames/s (%.2f to %.2f); depth 4 is %.2fx that.\n",
                  f1.median, f1.min, f1.max, depth4 / f1.median);
    md += line;
    std::fprintf(stderr, "depth 1, prefetch 0: %.2f frames/s\n", f1.median);
  }
  md += "\n### Real time at depth 4: the source paced like a camera, " + std::to_string(views) +
        " views per rate\n\n";
  md += "| source rate (frames/s) | completed frames/s | dropped at admission | frame latency p50 (ms) | p99 (ms) |\n";
  md += "|---:|---:|---:|---:|---:|\n";
  double sustained = 0;
  // The same views at every rate: the simulated sequence is made once (the capture stage keeps
  // it), and rates above the offline throughput show the drops.
  for (double rate : {3.0, 4.0, 6.0, 8.0, 10.0, 12.0, 16.0}) {
    Overrides o;
    o.sets = {"pipeline.depth=4", "pipeline.mode=realtime", kNoPictures, "capture.views=" + std::to_string(views),
              "capture.rate=" + std::to_string(rate)};
    const Graph g = bench::load_or_exit(graph_path, o, false);
    Scheduler s(g, {});
    RunResult result = s.run();
    if (!result.status.is_ok()) return 1;
    const auto& st = result.stats;
    const uint64_t dropped = st.frames_dropped();
    if (dropped == 0) sustained = std::max(sustained, rate);
    const double p50 = static_cast<double>(st.frame_latency.quantile_ns(0.5)) / 1e6;
    const double p99 = static_cast<double>(st.frame_latency.quantile_ns(0.99)) / 1e6;
    out["realtime"].push_back({{"rate", rate}, {"completed_fps", st.frames_completed / st.wall_seconds},
                               {"dropped", dropped}, {"admitted", st.frames_admitted}, {"latency_p50_ms", p50},
                               {"latency_p99_ms", p99}});
    std::snprintf(line, sizeof line, "| %.1f | %.2f | %llu of %llu | %.0f | %.0f |\n", rate,
                  st.frames_completed / st.wall_seconds, static_cast<unsigned long long>(dropped),
                  static_cast<unsigned long long>(st.frames_admitted), p50, p99);
    md += line;
    std::fprintf(stderr, "real time %.1f frames/s: %llu dropped, p99 %.0f ms\n", rate,
                 static_cast<unsigned long long>(dropped), p99);
  }
  out["realtime_sustained_fps"] = sustained;
  std::snprintf(line, sizeof line, "\nThe highest rate sustained with no drop: %.1f frames/s.\n", sustained);
  md += line;

  md += "\nPer stage at depth 4 (ms per frame, median of the runs; CPU time inside `process()`):\n\n| stage | ms per frame |\n|---|---:|\n";
  for (const auto& name : names) {
    const double ms = bench::spread(stage_ms[name]).median;
    out["stages_ms_per_frame"][name] = ms;
    std::snprintf(line, sizeof line, "| %s | %.1f |\n", name.c_str(), ms);
    md += line;
  }
  if (!json_path.empty()) std::ofstream(json_path) << out.dump(2) << "\n";
  if (!markdown_path.empty()) std::ofstream(markdown_path) << md;
  std::printf("%s", md.c_str());
  return 0;
}
