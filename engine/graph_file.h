// GraphFile: a graph file as written, before it is checked against the stage contracts.
//
// Every value keeps the place it was written, so the checks in graph.h can report
// `FILE:LINE:COL: error: ...`. The format is in docs/graph-files.md:
//
//   graph: busy_chain
//   pipeline: { depth: 4, workers: 2, mode: offline, on_error: stop }
//   stages:
//     source: { type: debug.counter, params: { frames: 200 } }
//     work:   { type: debug.busy, in: { in: source.out }, params: { ms: 1 } }
//     check:  { type: debug.check_order, in: { in: { from: work.out, capacity: 2, policy: block } } }
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "engine/diagnostics.h"

namespace graspflow {

/// A scalar as written and where.
struct Written {
  std::string text;
  SourceLocation where;
};

struct InputSpec {
  std::string port;
  SourceLocation where;  ///< the port's key
  std::string from_stage;
  std::string from_port;
  SourceLocation from_where;
  std::optional<Written> window;
  std::optional<Written> capacity;
  std::optional<Written> policy;
};

struct StageSpec {
  std::string name;
  SourceLocation where;  ///< the stage's key
  Written type;
  std::vector<std::pair<std::string, Written>> params;  ///< name, value
  std::vector<SourceLocation> param_where;              ///< each name's key, same order
  std::vector<InputSpec> inputs;
};

/// The pipeline section; a value that was not written is nullopt and takes its default.
struct PipelineSpec {
  std::optional<Written> depth;
  std::optional<Written> workers;
  std::optional<Written> mode;
  std::optional<Written> on_error;
  std::optional<Written> prefetch;
};

/// The lcm section: where the graph's LCM stages talk, and the statistics channel.
struct LcmSpec {
  std::optional<Written> url;
  std::optional<Written> stats_channel;
  std::optional<Written> stats_hz;
};

struct GraphFile {
  std::string file;
  std::string name;
  PipelineSpec pipeline;
  LcmSpec lcm;
  std::vector<StageSpec> stages;
};

/// Reads and parses a graph file. Syntax and shape errors go to `diags`.
GraphFile read_graph_file(const std::string& path, Diagnostics& diags);
/// The same, from text in memory; `file` names it in messages.
GraphFile parse_graph_text(const std::string& text, const std::string& file, Diagnostics& diags);

/// Command-line changes to a graph file, checked like the file itself.
struct Overrides {
  std::vector<std::string> sets;  ///< "STAGE.PARAM=VALUE"
  std::optional<std::string> depth;
  std::optional<std::string> workers;
  std::optional<std::string> mode;
  std::optional<std::string> lcm_url;
};

void apply_overrides(GraphFile& file, const Overrides& overrides, Diagnostics& diags);

}  // namespace graspflow
