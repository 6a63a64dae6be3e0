// GraphFile: a graph file as written, before it is checked against the stage contracts.
//
// Every value keeps the place it was written, so the checks in graph.h can report
// `FILE:LINE:COL: error: ...`. The format is in docs/graph-files.md:
//
//   graph: busy_chain
//   pipeline: { depth: 4, workers: 2, mode: offline, on_error: stop }
//   lcm: { url: "udpm://239.255.76.67:7667?ttl=0" }     # a section the bus registered
//   stages:
//     source: { type: debug.counter, params: { frames: 200 } }
//     work:   { type: debug.busy, in: { in: source.out }, params: { ms: 1 } }
//     check:  { type: debug.check_order, in: { in: { from: work.out, capacity: 2, policy: block } } }
#pragma once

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

/// One `key: value` of a stage's params, a section or an edge, as written; checked against
/// the declared settings in graph.h.
struct WrittenSetting {
  std::string name;
  SourceLocation name_where;
  Written value;
};
using WrittenSettings = std::vector<WrittenSetting>;

struct InputSpec {
  std::string port;
  SourceLocation where;  ///< the port's key
  std::string from_stage;
  std::string from_port;
  SourceLocation from_where;
  WrittenSettings queue;  ///< every key beside `from`: the edge's window, capacity, policy
};

struct StageSpec {
  std::string name;
  SourceLocation where;  ///< the stage's key
  Written type;
  WrittenSettings params;
  std::vector<InputSpec> inputs;
  /// The part of a split graph that runs the stage (`process: perception`); empty text when
  /// the file names none (docs/graph-files.md, "A graph split over processes").
  Written process;

  /// Sets (or replaces) the parameter `name`.
  void set_param(const std::string& name, Written value);
};

/// A top-level map other than `stages`: `pipeline`, the engine's own, or one that a library
/// registered (StageRegistry::add_section); a section nobody registered fails in graph.h.
struct SectionSpec {
  std::string name;
  SourceLocation where;  ///< its key
  WrittenSettings settings;
};

struct GraphFile {
  std::string file;
  std::string name;
  std::vector<SectionSpec> sections;  ///< in file order
  std::vector<StageSpec> stages;

  /// The section `name`, added (empty, placed at `where`) when the file has none.
  SectionSpec& section(const std::string& name, const SourceLocation& where);
};

/// Reads and parses a graph file. Syntax and shape errors go to `diags`.
GraphFile read_graph_file(const std::string& path, Diagnostics& diags);
/// The same, from text in memory; `file` names it in messages.
GraphFile parse_graph_text(const std::string& text, const std::string& file, Diagnostics& diags);

/// Command-line changes to a graph file, checked like the file itself.
struct Overrides {
  /// "STAGE.PARAM=VALUE", or "SECTION.KEY=VALUE" where no stage has that name.
  std::vector<std::string> sets;
  /// A section's key set by a flag of its own (`--depth 2` is pipeline.depth).
  struct SectionSet {
    std::string section, key, value;
    std::string flag;  ///< as typed, for messages: "--depth 2"
  };
  std::vector<SectionSet> section_sets;
};

void apply_overrides(GraphFile& file, const Overrides& overrides, Diagnostics& diags);

}  // namespace graspflow
