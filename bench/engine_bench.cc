// engine_bench: the engine's own throughput and overhead, as ratios measured in one run.
//
//   depth sweep  a chain of 8 debug.busy stages of 1 ms (spinning) behind a counter, on
//                2 workers, at depths 1, 2, 3, 4, 6, 8: frames/s, the speedup over depth 1,
//                and the fraction of the two-core work-conserving bound reached (2 frames per
//                the measured busy time of one frame).
//   overhead     chains of 1, 4 and 16 stages that do nothing (debug.busy with ms = 0): the
//                engine's time per stage per frame beyond a plain sequential loop that calls
//                the same stage objects' process() in the same run.
//
// Each figure is the median of --repeats runs, with the min and max beside it. Writes JSON
// (--json FILE), a Markdown table (--markdown FILE) and the depth sweep for gnuplot
// (--plot-data FILE); bench/run calls it.
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/graph.h"
#include "engine/registry.h"
#include "engine/scheduler.h"
#include "bench/measure.h"

namespace {

using namespace graspflow;
using bench::Spread;
using bench::spread;

std::string chain_yaml(int stages, double ms, int depth, int workers) {
  std::string y = "graph: chain\npipeline: { depth: " + std::to_string(depth) + ", workers: " +
                  std::to_string(workers) + " }\nstages:\n  source: { type: debug.counter, params: { frames: 0 } }\n";
  std::string prev = "source";
  for (int i = 1; i <= stages; ++i) {
    const std::string name = "s" + std::to_string(i);
    y.append("  ").append(name).append(": { type: debug.busy, in: { in: ").append(prev);
    y.append(".out }, params: { ms: ").append(std::to_string(ms)).append(" } }\n");
    prev = name;
  }
  return y;
}

Graph load(const std::string& yaml) { return bench::load_or_exit(yaml, {}, true); }

struct EngineRun {
  double seconds;
  double busy_seconds;  // summed over every stage
  uint64_t frames;
};

EngineRun run_engine(const Graph& g, uint64_t frames, bool cpu_time) {
  RunOptions o;
  o.max_frames = frames;
  o.cpu_time = cpu_time;  // for the work-conserving bound; off where it would be measured itself
  Scheduler s(g, o);
  RunResult r = s.run();
  if (!r.status.is_ok() || r.stats.frames_completed != frames) {
    std::fprintf(stderr, "engine_bench: run failed: %s\n", r.status.message().c_str());
    std::exit(1);
  }
  double busy = 0;
  for (const auto& st : r.stats.stages) busy += static_cast<double>(st.cpu_ns) / 1e9;
  return {r.stats.wall_seconds, busy, r.stats.frames_completed};
}

/// The same stage objects' process() called in a plain loop, frame after frame, on one thread.
double run_plain_loop(const Graph& g, uint64_t frames) {
  std::vector<std::unique_ptr<Stage>> stages;
  for (const auto& n : g.stages) {
    stages.push_back(n.type->create());
    if (!stages.back()->open(n.params).is_ok()) std::exit(1);
  }
  const auto t0 = Clock::now();
  for (uint64_t f = 0; f < frames; ++f) {
    Packet carried;
    for (size_t i = 0; i < stages.size(); ++i) {
      std::vector<std::vector<Packet>> inputs;
      if (i > 0) inputs.push_back({carried});
      FrameContext ctx(g.stages[i].type->contract, f, t0, std::move(inputs), nullptr);
      if (!stages[i]->process(ctx).is_ok()) std::exit(1);
      if (!ctx.outputs().empty()) carried = ctx.outputs()[0];
    }
  }
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
  int repeats = 5;
  std::string json_path, markdown_path, plot_path;
  bool quick = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--repeats") && i + 1 < argc) repeats = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--json") && i + 1 < argc) json_path = argv[++i];
    else if (!std::strcmp(argv[i], "--markdown") && i + 1 < argc) markdown_path = argv[++i];
    else if (!std::strcmp(argv[i], "--plot-data") && i + 1 < argc) plot_path = argv[++i];
    else if (!std::strcmp(argv[i], "--quick")) quick = true;
    else {
      std::fprintf(stderr, "usage: engine_bench [--repeats N] [--json FILE] [--markdown FILE] [--plot-data FILE] [--quick]\n");
      return 2;
    }
  }
  nlohmann::json out;
  std::string md;
  char line[512];

  // --- Depth sweep -------------------------------------------------------------------------
  const int workers = 2;
  const uint64_t sweep_frames = quick ? 60 : 300;
  md += "### Depth sweep: 8 x 1 ms stages, 2 workers\n\n";
  md += "| depth | frames/s (median) | min | max | speedup over depth 1 | of the two-core bound |\n";
  md += "|---:|---:|---:|---:|---:|---:|\n";
  double depth1 = 0;
  for (int depth : {1, 2, 3, 4, 6, 8}) {
    const Graph g = load(chain_yaml(8, 1.0, depth, workers));
    std::vector<double> fps, bound_fraction;
    for (int r = 0; r < repeats; ++r) {
      EngineRun e = run_engine(g, sweep_frames, true);
      fps.push_back(static_cast<double>(e.frames) / e.seconds);
      // Work-conserving bound: two cores can do at most 2 * wall seconds of stage work.
      const double bound_fps = workers * static_cast<double>(e.frames) / e.busy_seconds;
      bound_fraction.push_back(fps.back() / bound_fps);
    }
    const Spread f = spread(fps), b = spread(bound_fraction);
    if (depth == 1) depth1 = f.median;
    out["depth_sweep"].push_back({{"depth", depth},
                                  {"fps_median", f.median},
                                  {"fps_min", f.min},
                                  {"fps_max", f.max},
                                  {"speedup", f.median / depth1},
                                  {"bound_fraction", b.median}});
    std::snprintf(line, sizeof line, "| %d | %.1f | %.1f | %.1f | %.2fx | %.3f |\n", depth, f.median, f.min, f.max,
                  f.median / depth1, b.median);
    md += line;
    std::fprintf(stderr, "depth %d: %.1f frames/s (%.2fx), %.3f of the bound\n", depth, f.median, f.median / depth1,
                 b.median);
  }

  // --- Overhead ----------------------------------------------------------------------------
  const uint64_t overhead_frames = quick ? 2000 : 20000;
  md += "\n### Engine overhead: stages that do nothing\n\n";
  md += "| stages | depth | workers | plain loop us/frame | engine us/frame | overhead us per stage per frame (median) "
        "| min | max |\n";
  md += "|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  // Overhead per frame = fixed + marginal * stages, fitted by least squares per configuration:
  // the fixed part is the frame's admission and hand-off from the source thread, the marginal
  // part what one more stage costs.
  std::map<std::pair<int, int>, std::vector<std::pair<double, double>>> fit_points;
  for (int stages : {1, 4, 16}) {
    for (auto [depth, w] : {std::pair{1, 1}, std::pair{4, 2}}) {
      const Graph g = load(chain_yaml(stages, 0.0, depth, w));
      std::vector<double> per_stage, engine_us, loop_us;
      for (int r = 0; r < repeats; ++r) {
        const double loop = run_plain_loop(g, overhead_frames);
        const EngineRun e = run_engine(g, overhead_frames, false);
        loop_us.push_back(loop / overhead_frames * 1e6);
        engine_us.push_back(e.seconds / overhead_frames * 1e6);
        per_stage.push_back((e.seconds - loop) / overhead_frames / stages * 1e6);
      }
      const Spread p = spread(per_stage);
      fit_points[{depth, w}].push_back({static_cast<double>(stages), p.median * stages});
      out["overhead"].push_back({{"stages", stages},
                                 {"depth", depth},
                                 {"workers", w},
                                 {"loop_us_per_frame", spread(loop_us).median},
                                 {"engine_us_per_frame", spread(engine_us).median},
                                 {"overhead_us_per_stage_median", p.median},
                                 {"overhead_us_per_stage_min", p.min},
                                 {"overhead_us_per_stage_max", p.max}});
      std::snprintf(line, sizeof line, "| %d | %d | %d | %.2f | %.2f | %.2f | %.2f | %.2f |\n", stages, depth, w,
                    spread(loop_us).median, spread(engine_us).median, p.median, p.min, p.max);
      md += line;
      std::fprintf(stderr, "%2d no-op stages, depth %d, %d workers: %.2f us per stage per frame\n", stages, depth, w,
                   p.median);
    }
  }
  md += "\n| depth | workers | fixed us per frame | marginal us per stage per frame |\n|---:|---:|---:|---:|\n";
  for (const auto& [config, points] : fit_points) {
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (auto [x, y] : points) sx += x, sy += y, sxx += x * x, sxy += x * y;
    const double n = static_cast<double>(points.size());
    const double marginal = (n * sxy - sx * sy) / (n * sxx - sx * sx);
    const double fixed = (sy - marginal * sx) / n;
    out["overhead_fit"].push_back(
        {{"depth", config.first}, {"workers", config.second}, {"fixed_us_per_frame", fixed}, {"marginal_us_per_stage", marginal}});
    std::snprintf(line, sizeof line, "| %d | %d | %.2f | %.2f |\n", config.first, config.second, fixed, marginal);
    md += line;
  }
  out["repeats"] = repeats;

  if (!json_path.empty()) std::ofstream(json_path) << out.dump(2) << "\n";
  if (!markdown_path.empty()) std::ofstream(markdown_path) << md;
  if (!plot_path.empty()) {
    std::ofstream plot(plot_path);
    plot << "# depth fps_median fps_min fps_max bound_fps\n";
    for (const auto& row : out["depth_sweep"])
      plot << row["depth"] << " " << row["fps_median"] << " " << row["fps_min"] << " " << row["fps_max"] << " "
           << row["fps_median"].get<double>() / row["bound_fraction"].get<double>() << "\n";
  }
  std::printf("%s", md.c_str());
  return 0;
}
