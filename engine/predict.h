// Throughput, latency and bottleneck of a graph predicted before it runs (docs/benchmarks.md,
// "Predicted at load"): each stage's cost per frame, measured by an earlier run
// (`graspflow run --stats-json`: at depth 1 with one worker, so that no stage waited for a
// core, and for more workers best also at that many, whose costs include what stages running
// at once cost each other on shared memory and caches), played through a model of the
// engine's scheduling at the depth and worker count asked. The model is a simulation, not a formula, so that it takes into account what a
// formula leaves out: the source's own cost (a task on the workers, one call at a time) and
// its gate, serial stages taking frames in order, windows waiting for the producer's earlier
// frames, joins, stages skipped on some frames (their cost counts in the proportion they ran),
// the earliest-frame-first choice of the workers, and the cores they share.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/graph.h"
#include "engine/diagnostics.h"

namespace graspflow {

/// What the model knows of one stage, from a profile.
struct StageCost {
  double seconds_per_call = 0;  ///< wall time inside process(), per call
  double run_fraction = 1;      ///< of the frames that reached it, those it was called on
  double cpu_fraction = 1;      ///< of its wall time, on a core (cpu_seconds / busy_seconds; 1 when not measured)
};

/// Per-stage costs, by stage name, read from a `--stats-json` file.
struct Profile {
  std::string file;
  std::string graph;
  int depth = 0, workers = 0;
  uint64_t frames = 0;
  std::vector<std::pair<std::string, StageCost>> stages;
  const StageCost* find(const std::string& stage) const;
};

/// Reads a profile; the error names the file and what is missing or malformed.
Result<Profile> read_profile(const std::string& path);
Result<Profile> profile_from_json(const nlohmann::json& stats, const std::string& file);

struct Prediction {
  int depth = 0, workers = 0;
  double frames_per_second = 0;
  double latency_ms = 0;  ///< mean, from admission to retirement
  /// What holds the throughput: "source", "stage NAME (serial)", "workers", "cores",
  /// "depth" (each frame's own path through the graph, with no more frames in flight).
  std::string bottleneck;
  double bottleneck_use = 0;  ///< that resource's busy fraction (depth: frames in flight / depth)
};

/// A run of `frames` frames of the graph at `depth` and `workers` on `cores` cores, its stages
/// costed by `profile` (every stage of the graph must be in it). Offline mode, as profiled.
Result<Prediction> predict(const Graph& graph, const Profile& profile, int depth, int workers, int cores, int frames);

}  // namespace graspflow
