#include "cli/commands.h"

#include <pthread.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include "bus/lcm_section.h"
#include "bus/stats_publisher.h"
#include "cli/progress.h"
#include "engine/graph.h"
#include "engine/log.h"
#include "engine/predict.h"
#include "engine/registry.h"
#include "engine/scheduler.h"
#include "split/part_graph.h"

namespace graspflow::cli {

namespace {

void print_diagnostics(const Diagnostics& diags, const std::string& path) {
  std::cerr << diags.str();
  std::cerr << diags.size() << (diags.size() == 1 ? " error" : " errors") << " in " << path << "\n";
}

std::optional<Graph> load_or_report(const std::string& path, const Overrides& overrides) {
  Diagnostics diags;
  auto graph = load_graph(path, overrides, StageRegistry::global(), diags);
  if (!graph) print_diagnostics(diags, path);
  return graph;
}

/// The parts of a loaded graph, or nullopt (its errors printed).
std::optional<split::SplitPlan> plan_or_report(const Graph& graph) {
  Diagnostics diags;
  auto plan = split::plan_of(graph, diags);
  if (!plan) print_diagnostics(diags, graph.file);
  return plan;
}

std::string part_list(const split::SplitPlan& plan) {
  std::string list;
  for (const auto& p : plan.parts) list += (list.empty() ? "" : ", ") + p;
  return list;
}

}  // namespace

sigset_t watched_signals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGUSR1);  // our own "watch no more"
  return set;
}

void block_watched_signals() {
  const sigset_t set = watched_signals();
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
}

SignalWatcher::SignalWatcher(std::function<void()> on_stop, std::string doing) {
  set_ = watched_signals();
  thread_ = std::thread([this, on_stop = std::move(on_stop), doing = std::move(doing)] {
    bool stopping = false;
    for (;;) {
      int sig = 0;
      if (sigwait(&set_, &sig) != 0 || sig == SIGUSR1) return;
      if (stopping && sig == SIGINT) {
        std::fprintf(stderr, "\ngraspflow: second interrupt, stopping at once\n");
        std::_Exit(130);
      }
      stopping = true;
      std::fprintf(stderr, "\ngraspflow: %s, %s (interrupt again to stop at once)\n",
                   sig == SIGINT ? "interrupted" : "terminated", doing.c_str());
      on_stop();
    }
  });
}

SignalWatcher::~SignalWatcher() {
  pthread_kill(thread_.native_handle(), SIGUSR1);
  thread_.join();
}

namespace {

std::string ms(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", v);
  return buf;
}

/// The outputs that carried nothing on some of the frames that reached their stage: a graph
/// whose corner stage found nothing reads "corners.corners  0 of 30 frames", not only
/// "30 completed".
void print_outputs_carried(const RunStats& s) {
  if (s.frames_admitted == 0) return;
  bool header = false;
  for (size_t i = 0; i < s.stages.size(); ++i) {
    const StageStats& st = s.stages[i];
    for (const OutputCount& o : st.outputs) {
      if (o.carried == st.frames_reached()) continue;
      if (!header) std::printf("  outputs that carried nothing on some frames (the others carried something on every one):\n");
      header = true;
      const std::string name = s.stage_names[i] + "." + o.port;
      std::printf("    %-38s %llu of %llu frames%s\n", name.c_str(), static_cast<unsigned long long>(o.carried),
                  static_cast<unsigned long long>(st.frames_reached()), o.carried == 0 ? ": nothing on any" : "");
    }
  }
  if (!header) std::printf("  every output carried something on every frame that reached its stage\n");
}

void print_summary(const RunStats& s) {
  const auto j = s.to_json();
  std::printf("graph %s: %llu frames completed in %.2f s (%.1f frames/s), after %.2f s opening the stages; "
              "depth %d, %d workers, %s\n",
              s.graph.c_str(), static_cast<unsigned long long>(s.frames_completed), s.wall_seconds,
              j["frames_per_second"].get<double>(), s.open_seconds, s.depth, s.workers, s.mode.c_str());
  std::printf("  frames: admitted %llu, completed %llu, dropped %llu, failed %llu; in flight at most %llu\n",
              static_cast<unsigned long long>(s.frames_admitted), static_cast<unsigned long long>(s.frames_completed),
              static_cast<unsigned long long>(s.frames_dropped()), static_cast<unsigned long long>(s.frames_failed),
              static_cast<unsigned long long>(s.in_flight_max));
  for (const auto& [reason, n] : s.dropped_by_reason)
    std::printf("  dropped %llu: %s\n", static_cast<unsigned long long>(n), reason.c_str());
  const auto& fl = j["frame_latency_ms"];
  std::printf("  frame latency ms: p50 %s, p95 %s, p99 %s, max %s\n", ms(fl["p50"]).c_str(), ms(fl["p95"]).c_str(),
              ms(fl["p99"]).c_str(), ms(fl["max"]).c_str());
  std::printf("  %-20s %8s %8s %7s %10s %9s %9s\n", "stage", "frames", "skipped", "failed", "busy_s", "p50_ms",
              "p99_ms");
  const bool any_superseded =
      std::any_of(s.stages.begin(), s.stages.end(), [](const StageStats& st) { return st.superseded > 0; });
  for (size_t i = 0; i < s.stages.size(); ++i) {
    const StageStats& st = s.stages[i];
    std::printf("  %-20s %8llu %8llu %7llu %10.3f %9s %9s\n", s.stage_names[i].c_str(),
                static_cast<unsigned long long>(st.frames), static_cast<unsigned long long>(st.skipped),
                static_cast<unsigned long long>(st.failed), static_cast<double>(st.busy_ns) / 1e9,
                ms(static_cast<double>(st.latency.quantile_ns(0.5)) / 1e6).c_str(),
                ms(static_cast<double>(st.latency.quantile_ns(0.99)) / 1e6).c_str());
  }
  if (any_superseded)  // a column only graphs with `supersede` need
    for (size_t i = 0; i < s.stages.size(); ++i)
      if (s.stages[i].superseded)
        std::printf("  superseded at %s: %llu frames (a newer one was ready)\n", s.stage_names[i].c_str(),
                    static_cast<unsigned long long>(s.stages[i].superseded));
  print_outputs_carried(s);
  std::printf("  %-40s %8s %9s %6s\n", "edge", "packets", "queue_max", "drops");
  for (size_t i = 0; i < s.edges.size(); ++i)
    std::printf("  %-40s %8llu %9llu %6llu\n", s.edge_names[i].c_str(),
                static_cast<unsigned long long>(s.edges[i].packets),
                static_cast<unsigned long long>(s.edges[i].queue_max),
                static_cast<unsigned long long>(s.edges[i].drops));
}

/// What the stages had to say (Stage::report): report.results' findings, pictures written.
void print_reports(const std::vector<std::pair<std::string, std::string>>& reports) {
  if (reports.empty()) return;
  std::printf("what the graph found:\n");
  for (const auto& [stage, text] : reports) {
    std::string indented = "  " + stage + ": ";
    for (char c : text) indented += c == '\n' ? std::string("\n    ") : std::string(1, c);
    std::printf("%s\n", indented.c_str());
  }
}

/// A DOT quoted string. (Not named `quoted`: ADL would pick std::quoted for a non-const
/// std::string, and that escapes the backslash of a DOT line break.)
std::string dot_id(const std::string& s) { return "\"" + s + "\""; }

/// A line break inside a DOT label: the two characters backslash and n.
const std::string kDotNewline = "\\n";

}  // namespace

int cell_trial_command(const std::function<int(const std::atomic<bool>& interrupted)>& trial,
                       const std::function<std::string()>& text, const std::string& report) {
  std::atomic<bool> interrupted{false};
  int status = 0;
  {
    SignalWatcher signals([&interrupted] { interrupted = true; }, "ending the trial after the motion in progress");
    status = trial(interrupted);
  }
  if (status == 2) return 2;
  const std::string out = text();
  std::fputs(out.c_str(), stdout);
  if (!report.empty()) {
    std::ofstream file(report);
    file << out;
    if (!file) {
      log_note("cannot write " + report);
      return 1;
    }
  }
  return status;
}

int run(const RunCommand& command) {
  auto graph = load_or_report(command.graph, command.overrides);
  if (!graph) return 2;
  const auto plan = plan_or_report(*graph);
  if (!plan) return 2;
  if (!command.process.empty()) {
    if (!plan->is_split()) {
      log_note(command.graph + ": --process " + command.process + ": the graph is not split (no stage names a "
               "`process:`; docs/graph-files.md)");
      return 2;
    }
    Diagnostics diags;
    auto part = split::part_graph(*graph, *plan, command.process, diags);
    if (!part) {
      print_diagnostics(diags, command.graph);
      return 2;
    }
    graph = std::move(part);
  } else if (plan->is_split()) {
    log_note(command.graph + ": the graph's parts (" + part_list(*plan) +
             ") all run in this process; --process NAME runs one of them");
  }

  RunOptions options;
  options.max_frames = command.frames;
  options.trace = !command.trace.empty();
  options.cpu_time = command.cpu_time;
  options.on_failure = [](const std::string& message) { log_note(message); };
  Scheduler scheduler(*graph, options);
  const bus::LcmSection lcm = bus::LcmSection::of(*graph);
  std::shared_ptr<bus::LcmBus> stats_bus;
  if (!lcm.stats_channel.empty()) {
    auto opened = bus::LcmBus::open(lcm.url);
    if (!opened) {
      log_note(command.graph + ": lcm.stats_channel: " + opened.message());
      return 1;
    }
    stats_bus = *opened;
  }
  RunResult result;
  {
    SignalWatcher signals([&scheduler] { scheduler.request_stop(); }, "draining the frames in flight");
    std::optional<bus::StatsPublisher> stats;
    if (stats_bus) stats.emplace(scheduler, *graph, stats_bus, lcm.stats_channel, lcm.stats_hz);
    std::optional<ProgressLine> progress;
    if (!command.quiet && isatty(STDERR_FILENO)) progress.emplace(scheduler);
    result = scheduler.run();
  }

  if (!command.quiet) {
    print_summary(result.stats);
    print_reports(result.reports);
  }
  int status = 0;
  if (!command.stats_json.empty()) {
    std::ofstream out(command.stats_json);
    nlohmann::json j = result.stats.to_json();
    for (const auto& [stage, text] : result.reports) j["reports"][stage] = text;
    out << j.dump(2) << "\n";
    if (!out) {
      log_note("cannot write " + command.stats_json);
      status = 1;
    }
  }
  if (result.trace && !result.trace->write(command.trace, result.stats.stage_names, graph->pipeline.workers)) {
    log_note("cannot write " + command.trace);
    status = 1;
  }
  if (!result.status.is_ok()) {
    std::fflush(stdout);  // the figures before the failure, in a log too
    log_note("run failed: " + result.status.message());
    return 1;
  }
  return status;
}

int check(const std::string& path, const Overrides& overrides, const PredictOptions& predict) {
  auto graph = load_or_report(path, overrides);
  if (!graph) return 2;
  std::printf("%s: ok: graph '%s', %zu stages, %zu edges, depth %d, %d workers, %s\n", path.c_str(),
              graph->name.c_str(), graph->stages.size(), graph->edges.size(), graph->pipeline.depth,
              graph->pipeline.workers, to_string(graph->pipeline.mode));
  const auto plan = plan_or_report(*graph);
  if (!plan) return 2;
  if (plan->is_split()) {
    std::printf("split into %zu processes (graspflow run %s --process NAME runs one):\n", plan->parts.size(),
                path.c_str());
    for (const auto& part : plan->parts) {
      std::string stages;
      for (int i : plan->stages_of(part)) stages += (stages.empty() ? "" : ", ") + graph->stages[i].name;
      std::printf("  %-14s %s%s\n", part.c_str(), stages.c_str(), part == plan->parts.front() ? " (the source)" : "");
    }
    for (const auto& link : plan->links) {
      std::printf("  link %s -> %s on %s:", link.from.c_str(), link.to.c_str(), link.channel.c_str());
      for (const auto& port : link.ports) std::printf(" %s (%s)", port.name.c_str(), port.type.name.c_str());
      std::printf("\n");
    }
  }
  if (predict.profiles.empty()) return 0;
  std::vector<Profile> profiles;
  for (const std::string& path : predict.profiles) {
    auto profile = read_profile(path);
    if (!profile) {
      std::fprintf(stderr, "graspflow check: %s\n", profile.message().c_str());
      return 2;
    }
    profiles.push_back(std::move(*profile));
  }
  const int cores = predict.cores > 0 ? predict.cores : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const std::vector<int> depths = predict.depths.empty() ? std::vector<int>{graph->pipeline.depth} : predict.depths;
  const std::vector<int> workers = predict.workers.empty() ? std::vector<int>{graph->pipeline.workers} : predict.workers;
  for (int w : workers) {
    const Profile* profile = &profiles.front();
    for (const Profile& p : profiles)
      if (std::abs(p.workers - w) < std::abs(profile->workers - w) ||
          (std::abs(p.workers - w) == std::abs(profile->workers - w) && p.workers < profile->workers))
        profile = &p;
    const int frames = predict.frames > 0 ? predict.frames : static_cast<int>(std::min<uint64_t>(profile->frames, 100000));
    std::printf("predicted from %s (graph '%s' at depth %d, %d workers, %llu frames) for a run of %d frames on %d "
                "cores, offline:\n",
                profile->file.c_str(), profile->graph.c_str(), profile->depth, profile->workers,
                static_cast<unsigned long long>(profile->frames), frames, cores);
    std::printf("  %5s %7s %10s %11s  %s\n", "depth", "workers", "frames/s", "latency_ms", "bottleneck (busy)");
    for (int d : depths) {
      auto p = graspflow::predict(*graph, *profile, d, w, cores, frames);
      if (!p) {
        std::fprintf(stderr, "graspflow check: %s\n", p.message().c_str());
        return 2;
      }
      std::printf("  %5d %7d %10.2f %11.1f  %s (%.0f %%)\n", d, w, p->frames_per_second, p->latency_ms,
                  p->bottleneck.c_str(), 100 * p->bottleneck_use);
    }
  }
  return 0;
}

int list_stages(const std::string& only_type, bool markdown) {
  const auto types = StageRegistry::global().all();
  bool found = false;
  for (const StageType* t : types) {
    const Contract& c = t->contract;
    if (!only_type.empty() && c.type != only_type) continue;
    found = true;
    std::ostringstream o;
    const auto port_lines = [&](const char* title, const std::vector<PortSpec>& ports) {
      if (ports.empty()) return;
      if (markdown) {
        o << "\n" << title << ":\n\n| port | type | | description |\n|---|---|---|---|\n";
        for (const auto& p : ports)
          o << "| `" << p.name << "` | `" << p.type.name << "` | " << (p.gates ? "optional, gates" : p.optional ? "optional" : "") << " | "
            << p.description << " |\n";
      } else {
        o << "  " << title << ":\n";
        for (const auto& p : ports) {
          char line[256];
          std::snprintf(line, sizeof line, "    %-14s %-14s %-9s %s\n", p.name.c_str(), p.type.name.c_str(),
                        p.gates ? "gates" : p.optional ? "optional" : "", p.description.c_str());
          o << line;
        }
      }
    };
    if (markdown) {
      o << "### `" << c.type << "`\n\n" << c.summary << ". Concurrency: " << c.concurrency_str() << ".";
      if (c.provenance) o << " Reads each frame's provenance (docs/lcm.md, \"Provenance\").";
      if (!c.source_reference.empty()) o << " Implements " << c.source_reference << ".";
      o << "\n";
    } else {
      o << c.type << "  (" << c.concurrency_str() << (c.provenance ? ", reads provenance" : "") << ")\n  "
        << c.summary << "\n";
      if (!c.source_reference.empty()) o << "  implements " << c.source_reference << "\n";
    }
    port_lines("inputs", c.inputs);
    port_lines("outputs", c.outputs);
    if (!c.params.empty()) {
      if (markdown) {
        o << "\nparameters:\n\n| name | type | default | range | unit | description |\n|---|---|---|---|---|---|\n";
        for (const auto& p : c.params)
          o << "| `" << p.name << "` | " << to_string(p.type) << " | `" << format_param(p.default_value) << "` | "
            << p.range_str() << " | " << p.unit << " | " << p.description << " |\n";
      } else {
        o << "  params:\n";
        for (const auto& p : c.params) {
          char line[512];
          std::snprintf(line, sizeof line, "    %-14s %-7s = %-10s %-22s %-9s %s\n", p.name.c_str(),
                        to_string(p.type), format_param(p.default_value).c_str(), p.range_str().c_str(),
                        p.unit.c_str(), p.description.c_str());
          o << line;
        }
      }
    }
    std::cout << o.str() << "\n";
  }
  if (!found) {
    log_note("no stage type '" + only_type + "' (graspflow stages lists them)");
    return 2;
  }
  return 0;
}

int dot(const std::string& path, const Overrides& overrides) {
  auto graph = load_or_report(path, overrides);
  if (!graph) return 2;
  std::cout << "digraph " << dot_id(graph->name.empty() ? "graph" : graph->name) << " {\n"
            << "  rankdir=LR;\n  node [shape=box, fontname=\"Helvetica\"];\n"
            << "  label=" << dot_id("depth " + std::to_string(graph->pipeline.depth) + ", " +
                                    std::to_string(graph->pipeline.workers) + " workers, " +
                                    to_string(graph->pipeline.mode))
            << ";\n";
  const auto plan = plan_or_report(*graph);
  if (!plan) return 2;
  for (const auto& part : plan->parts) {
    // The parts of a split graph are boxes of their own, one per process.
    if (plan->is_split())
      std::cout << "  subgraph " << dot_id("cluster_" + part) << " {\n    label=" << dot_id("process " + part)
                << "; style=dashed;\n";
    for (int i : plan->stages_of(part)) {
      const StageNode& s = graph->stages[i];
      // Serial stages are drawn bold: they bound the pipeline's parallelism.
      std::cout << (plan->is_split() ? "    " : "  ") << dot_id(s.name) << " [label="
                << dot_id(s.name + kDotNewline + s.type->contract.type)
                << (s.concurrency == Concurrency::Serial ? ", style=bold" : "") << "];\n";
    }
    if (plan->is_split()) std::cout << "  }\n";
  }
  for (const auto& e : graph->edges) {
    const auto& from = graph->stages[e.from_stage];
    const auto& to = graph->stages[e.to_stage];
    std::string label = from.type->contract.outputs[e.from_port].name + " → " + to.type->contract.inputs[e.to_port].name;
    if (e.window > 1) label += kDotNewline + "window " + std::to_string(e.window);
    if (e.capacity != graph->pipeline.depth || e.policy != QueuePolicy::Block)
      label += kDotNewline + std::to_string(e.capacity) + ", " + to_string(e.policy);
    if (e.supersede) label += kDotNewline + "supersede";
    std::cout << "  " << dot_id(from.name) << " -> " << dot_id(to.name) << " [label=" << dot_id(label) << "];\n";
  }
  std::cout << "}\n";
  return 0;
}

}  // namespace graspflow::cli
