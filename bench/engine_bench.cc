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
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <thread>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include <nlohmann/json.hpp>
#include <oneapi/tbb/flow_graph.h>
#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/parallel_pipeline.h>

#include "engine/graph.h"
#include "engine/registry.h"
#include "engine/allocator.h"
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

/// A source fanning out to `branches` debug.busy stages of `ms` each, joined again by one
/// debug.join: no link can be fused, every branch is a task of its own.
std::string join_yaml(int branches, double ms, int depth, int workers) {
  std::string y = "graph: join\npipeline: { depth: " + std::to_string(depth) + ", workers: " +
                  std::to_string(workers) + " }\nstages:\n  source: { type: debug.counter, params: { frames: 0 } }\n";
  std::string join = "  join: { type: debug.join, in: { ";
  for (int i = 1; i <= branches; ++i) {
    const std::string name = "b" + std::to_string(i);
    y.append("  ").append(name).append(": { type: debug.busy, in: { in: source.out }, params: { ms: ");
    y.append(std::to_string(ms)).append(" } }\n");
    join.append(i > 1 ? ", " : "").append("in" + std::to_string(i) + ": " + name + ".out");
  }
  return y + join + " } }\n";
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
    std::fprintf(stderr, "engine_bench: run failed: %s (%llu of %llu frames completed)\n", r.status.message().c_str(),
                 static_cast<unsigned long long>(r.stats.frames_completed), static_cast<unsigned long long>(frames));
    std::exit(1);
  }
  double busy = 0;
  for (const auto& st : r.stats.stages) busy += static_cast<double>(st.cpu_ns) / 1e9;
  return {r.stats.wall_seconds, busy, r.stats.frames_completed};
}

/// The same stage objects' process() called in a plain loop, frame after frame, on one thread.
double run_plain_loop(const Graph& g, uint64_t frames);

/// The graph's stages, opened, for the loops below that call them without the engine.
std::vector<std::unique_ptr<Stage>> open_stages(const Graph& g) {
  std::vector<std::unique_ptr<Stage>> stages;
  for (const auto& n : g.stages) {
    stages.push_back(n.type->create());
    if (!stages.back()->open(n.params).is_ok()) std::exit(1);
  }
  return stages;
}

/// One call of stage i on the packet of the stage before it.
Packet call(const Graph& g, std::vector<std::unique_ptr<Stage>>& stages, size_t i, uint64_t seq, const Packet& in) {
  std::vector<std::vector<Packet>> inputs;
  if (i > 0) inputs.push_back({in});
  FrameContext ctx(g.stages[i].type->contract, seq, Clock::time_point{}, std::move(inputs), nullptr);
  if (!stages[i]->process(ctx).is_ok()) std::exit(1);
  return ctx.outputs().empty() ? Packet() : ctx.outputs()[0];
}

/// The source's frames for oneTBB (parallel_pipeline's first filter, the flow graph's input
/// node): stage 0's calls, numbered from `next`, until `frames` are made.
auto frame_maker(const Graph& g, std::vector<std::unique_ptr<Stage>>& stages, uint64_t frames, uint64_t& next) {
  return [&g, &stages, frames, &next](tbb::flow_control& fc) -> std::pair<uint64_t, Packet> {
    if (next >= frames) {
      fc.stop();
      return {};
    }
    const uint64_t seq = next++;
    return {seq, call(g, stages, 0, seq, Packet())};
  };
}

/// oneTBB's parallel_pipeline running the same stage objects: a serial first filter (the
/// source), one parallel filter per stage, `depth` tokens, `threads` threads in all.
double run_tbb_pipeline(const Graph& g, uint64_t frames, int depth, int threads) {
  auto stages = open_stages(g);
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(threads));
  uint64_t next = 0;
  const auto t0 = Clock::now();
  auto chain = tbb::make_filter<void, std::pair<uint64_t, Packet>>(tbb::filter_mode::serial_in_order,
                                                                   frame_maker(g, stages, frames, next));
  for (size_t i = 1; i < stages.size(); ++i)
    chain = chain & tbb::make_filter<std::pair<uint64_t, Packet>, std::pair<uint64_t, Packet>>(
                        tbb::filter_mode::parallel, [&, i](std::pair<uint64_t, Packet> f) {
                          return std::pair{f.first, call(g, stages, i, f.first, f.second)};
                        });
  tbb::parallel_pipeline(static_cast<size_t>(depth),
                         chain & tbb::make_filter<std::pair<uint64_t, Packet>, void>(
                                     tbb::filter_mode::parallel, [](std::pair<uint64_t, Packet>) {}));
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// oneTBB's flow graph: an input node (the source), a limiter of `depth` frames, one
/// function node of unlimited concurrency per stage.
double run_tbb_flow_graph(const Graph& g, uint64_t frames, int depth, int threads) {
  using Frame = std::pair<uint64_t, Packet>;
  auto stages = open_stages(g);
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(threads));
  tbb::flow::graph graph;
  uint64_t next = 0;
  tbb::flow::input_node<Frame> source(graph, frame_maker(g, stages, frames, next));
  tbb::flow::limiter_node<Frame> in_flight(graph, static_cast<size_t>(depth));
  std::vector<std::unique_ptr<tbb::flow::function_node<Frame, Frame>>> nodes;
  for (size_t i = 1; i < stages.size(); ++i)
    nodes.push_back(std::make_unique<tbb::flow::function_node<Frame, Frame>>(
        graph, tbb::flow::unlimited, [&, i](Frame f) { return Frame{f.first, call(g, stages, i, f.first, f.second)}; }));
  tbb::flow::function_node<Frame, tbb::flow::continue_msg> sink(graph, tbb::flow::unlimited,
                                                                 [](Frame) { return tbb::flow::continue_msg(); });
  tbb::flow::make_edge(source, in_flight);
  tbb::flow::make_edge(in_flight, *nodes.front());
  for (size_t i = 1; i < nodes.size(); ++i) tbb::flow::make_edge(*nodes[i - 1], *nodes[i]);
  tbb::flow::make_edge(*nodes.back(), sink);
  tbb::flow::make_edge(sink, in_flight.decrementer());
  const auto t0 = Clock::now();
  source.activate();
  graph.wait_for_all();
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// The stage called `name`'s index in the graph.
size_t stage_index(const Graph& g, const std::string& name) {
  for (size_t i = 0; i < g.stages.size(); ++i)
    if (g.stages[i].name == name) return i;
  std::fprintf(stderr, "engine_bench: no stage '%s'\n", name.c_str());
  std::exit(1);
}

/// oneTBB's flow graph on join_yaml(8, ...)'s graph and its stage objects: the input node, a
/// limiter of `depth` frames, the eight branches as function nodes of unlimited concurrency
/// fed by the source's broadcast, a join node matching the branches' packets by frame, and a
/// function node calling debug.join on them.
double run_tbb_flow_graph_join(const Graph& g, uint64_t frames, int depth, int threads) {
  using Frame = std::pair<uint64_t, Packet>;
  using Eight = std::tuple<Frame, Frame, Frame, Frame, Frame, Frame, Frame, Frame>;
  auto stages = open_stages(g);
  const size_t join_stage = stage_index(g, "join");
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(threads));
  tbb::flow::graph graph;
  uint64_t next = 0;
  tbb::flow::input_node<Frame> input(graph, frame_maker(g, stages, frames, next));
  tbb::flow::limiter_node<Frame> in_flight(graph, static_cast<size_t>(depth));
  std::vector<std::unique_ptr<tbb::flow::function_node<Frame, Frame>>> branches;
  for (int b = 1; b <= 8; ++b) {
    const size_t i = stage_index(g, "b" + std::to_string(b));
    branches.push_back(std::make_unique<tbb::flow::function_node<Frame, Frame>>(
        graph, tbb::flow::unlimited, [&, i](Frame f) { return Frame{f.first, call(g, stages, i, f.first, f.second)}; }));
  }
  const auto tag = [](const Frame& f) -> tbb::flow::tag_value { return f.first; };
  tbb::flow::join_node<Eight, tbb::flow::tag_matching> match(graph, tag, tag, tag, tag, tag, tag, tag, tag);
  tbb::flow::function_node<Eight, tbb::flow::continue_msg> joined(graph, tbb::flow::unlimited, [&](const Eight& t) {
    std::vector<std::vector<Packet>> inputs = {{std::get<0>(t).second}, {std::get<1>(t).second}, {std::get<2>(t).second},
                                               {std::get<3>(t).second}, {std::get<4>(t).second}, {std::get<5>(t).second},
                                               {std::get<6>(t).second}, {std::get<7>(t).second}};
    FrameContext ctx(g.stages[join_stage].type->contract, std::get<0>(t).first, Clock::time_point{}, std::move(inputs),
                     nullptr);
    if (!stages[join_stage]->process(ctx).is_ok()) std::exit(1);
    return tbb::flow::continue_msg();
  });
  tbb::flow::make_edge(input, in_flight);
  for (auto& b : branches) tbb::flow::make_edge(in_flight, *b);
  tbb::flow::make_edge(*branches[0], tbb::flow::input_port<0>(match));
  tbb::flow::make_edge(*branches[1], tbb::flow::input_port<1>(match));
  tbb::flow::make_edge(*branches[2], tbb::flow::input_port<2>(match));
  tbb::flow::make_edge(*branches[3], tbb::flow::input_port<3>(match));
  tbb::flow::make_edge(*branches[4], tbb::flow::input_port<4>(match));
  tbb::flow::make_edge(*branches[5], tbb::flow::input_port<5>(match));
  tbb::flow::make_edge(*branches[6], tbb::flow::input_port<6>(match));
  tbb::flow::make_edge(*branches[7], tbb::flow::input_port<7>(match));
  tbb::flow::make_edge(match, joined);
  tbb::flow::make_edge(joined, in_flight.decrementer());
  const auto t0 = Clock::now();
  input.activate();
  graph.wait_for_all();
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// Resident memory now, in MiB (/proc/self/statm).
double resident_mib() {
  std::ifstream statm("/proc/self/statm");
  long pages = 0, resident = 0;
  statm >> pages >> resident;
  return static_cast<double>(resident) * static_cast<double>(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

struct MemoryRun {
  double after_tenth = 0, at_end = 0, peak = 0;
};

/// Runs `frames` frames while sampling resident memory every 10 ms.
MemoryRun run_for_memory(const Graph& g, uint64_t frames) {
  RunOptions o;
  o.max_frames = frames;
  Scheduler s(g, o);
  MemoryRun m;
  std::atomic<bool> done{false};
  std::thread sampler([&] {
    while (!done) {
      const double now = resident_mib();
      m.peak = std::max(m.peak, now);
      if (m.after_tenth == 0 && s.progress().completed >= frames / 10) m.after_tenth = now;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  });
  RunResult r = s.run();
  done = true;
  sampler.join();
  m.at_end = resident_mib();
  if (!r.status.is_ok() || r.stats.frames_completed != frames) std::exit(1);
  return m;
}

double run_plain_loop(const Graph& g, uint64_t frames) {
  auto stages = open_stages(g);
  const auto t0 = Clock::now();
  for (uint64_t f = 0; f < frames; ++f) {
    Packet carried;
    for (size_t i = 0; i < stages.size(); ++i) carried = call(g, stages, i, f, carried);
  }
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
  keep_freed_memory();  // as graspflow itself does
  int repeats = 5;
  std::string json_path, markdown_path, plot_path;
  bool quick = false;
  std::string only;  // one part alone: sweep, overhead, peers or memory
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--repeats") && i + 1 < argc) repeats = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--json") && i + 1 < argc) json_path = argv[++i];
    else if (!std::strcmp(argv[i], "--markdown") && i + 1 < argc) markdown_path = argv[++i];
    else if (!std::strcmp(argv[i], "--plot-data") && i + 1 < argc) plot_path = argv[++i];
    else if (!std::strcmp(argv[i], "--quick")) quick = true;
    else if (!std::strcmp(argv[i], "--only") && i + 1 < argc) only = argv[++i];
    else {
      std::fprintf(stderr,
                   "usage: engine_bench [--repeats N] [--json FILE] [--markdown FILE] [--plot-data FILE] [--quick]\n"
                   "                    [--only sweep|overhead|peers|memory]\n");
      return 2;
    }
  }
  nlohmann::json out;
  std::string md;
  char line[512];

  const auto wanted = [&only](const char* part) { return only.empty() || only == part; };
  const uint64_t overhead_frames = quick ? 2000 : 20000;

  // --- Depth sweep -------------------------------------------------------------------------
  if (wanted("sweep")) {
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
  }

  // --- Overhead ----------------------------------------------------------------------------
  if (wanted("overhead")) {
    md += "\n### Engine overhead: stages that do nothing\n\n";
    md += "| stages | depth | workers | plain loop us/frame | engine us/frame | overhead us per stage per frame (median) "
          "| min | max |\n";
    md += "|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    // Overhead per frame = fixed + marginal * stages, fitted by least squares per configuration:
    // the fixed part is the frame's admission and its two trips through the lock, the marginal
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
          {{"depth", config.first},
           {"workers", config.second},
           {"fixed_us_per_frame", fixed},
           {"marginal_us_per_stage", marginal}});
      std::snprintf(line, sizeof line, "| %d | %d | %.2f | %.2f |\n", config.first, config.second, fixed, marginal);
      md += line;
    }
  }

  // --- Peers: oneTBB on the same stage objects ---------------------------------------------
  if (wanted("peers")) {
    md += "\n### Against oneTBB: the same stage objects, depth 4, 2 threads for the stages\n\n";
    md += "| chain | graspflow us/frame | parallel_pipeline us/frame | flow graph us/frame | graspflow / "
          "parallel_pipeline | graspflow / flow graph |\n|---|---:|---:|---:|---:|---:|\n";
    for (auto [stages, ms] : {std::pair{1, 0.0}, std::pair{4, 0.0}, std::pair{16, 0.0}, std::pair{8, 1.0}}) {
      const Graph g = load(chain_yaml(stages, ms, 4, 2));
      const uint64_t frames = ms > 0 ? (quick ? 60 : 300) : overhead_frames;
      std::vector<double> ours, pipeline, flow, r_pipeline, r_flow;
      for (int r = 0; r < repeats; ++r) {
        ours.push_back(run_engine(g, frames, false).seconds / frames * 1e6);
        pipeline.push_back(run_tbb_pipeline(g, frames, 4, 2) / frames * 1e6);
        flow.push_back(run_tbb_flow_graph(g, frames, 4, 2) / frames * 1e6);
        r_pipeline.push_back(ours.back() / pipeline.back());
        r_flow.push_back(ours.back() / flow.back());
      }
      const std::string name = std::to_string(stages) + (ms > 0 ? " x 1 ms" : " x nothing");
      out["peers"].push_back({{"chain", name},
                              {"graspflow_us_per_frame", spread(ours).median},
                              {"tbb_parallel_pipeline_us_per_frame", spread(pipeline).median},
                              {"tbb_flow_graph_us_per_frame", spread(flow).median},
                              {"ratio_to_parallel_pipeline", spread(r_pipeline).median},
                              {"ratio_to_flow_graph", spread(r_flow).median}});
      std::snprintf(line, sizeof line, "| %s | %.2f | %.2f | %.2f | %.2f | %.2f |\n", name.c_str(), spread(ours).median,
                    spread(pipeline).median, spread(flow).median, spread(r_pipeline).median, spread(r_flow).median);
      md += line;
      std::fprintf(stderr, "%s: graspflow %.2f us/frame, parallel_pipeline %.2f, flow graph %.2f\n", name.c_str(),
                   spread(ours).median, spread(pipeline).median, spread(flow).median);
    }

    // A join-heavy graph, where fused links do not help: only the flow graph can express it.
    {
      const Graph g = load(join_yaml(8, 0.0, 4, 2));
      std::vector<double> ours, flow, ratio;
      for (int r = 0; r < repeats; ++r) {
        ours.push_back(run_engine(g, overhead_frames, false).seconds / overhead_frames * 1e6);
        flow.push_back(run_tbb_flow_graph_join(g, overhead_frames, 4, 2) / overhead_frames * 1e6);
        ratio.push_back(ours.back() / flow.back());
      }
      out["peers"].push_back({{"chain", "8 branches x nothing, joined"},
                              {"graspflow_us_per_frame", spread(ours).median},
                              {"tbb_flow_graph_us_per_frame", spread(flow).median},
                              {"ratio_to_flow_graph", spread(ratio).median}});
      std::snprintf(line, sizeof line, "| 8 branches x nothing, joined | %.2f | - | %.2f | - | %.2f |\n",
                    spread(ours).median, spread(flow).median, spread(ratio).median);
      md += line;
      std::fprintf(stderr, "8 branches joined: graspflow %.2f us/frame, flow graph %.2f\n", spread(ours).median,
                   spread(flow).median);
    }
  }

  // --- Memory -------------------------------------------------------------------------------
  if (wanted("memory")) {
    const uint64_t frames = 10000;
    const Graph g = load(chain_yaml(8, 0.05, 4, 2));
    const MemoryRun m = run_for_memory(g, frames);
    out["memory"] = {{"frames", frames}, {"depth", 4}, {"rss_mib_after_tenth", m.after_tenth},
                     {"rss_mib_at_end", m.at_end}, {"rss_mib_peak", m.peak}};
    std::snprintf(line, sizeof line,
                  "\n### Memory: 10,000 frames of 8 x 0.05 ms stages at depth 4\n\n| resident after 1,000 frames "
                  "| at the end | peak |\n|---:|---:|---:|\n| %.1f MiB | %.1f MiB | %.1f MiB |\n",
                  m.after_tenth, m.at_end, m.peak);
    md += line;
    std::fprintf(stderr, "memory: %.1f MiB after 1,000 frames, %.1f MiB at the end, peak %.1f\n", m.after_tenth,
                 m.at_end, m.peak);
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
