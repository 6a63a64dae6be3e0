// Graph: a graph file checked against the stage contracts, ready to run.
//
// build_graph() performs every check that can be made before a frame runs and reports each
// failure with its place: unknown sections, stage types, ports and parameters, parameters of
// the wrong type or out of range or against a rule of their stage, ports of different types
// connected, required inputs left unconnected, duplicate names, cycles, and a graph without
// exactly one source. Its steps, in order: the sections, the stages, the edges, the source,
// the topological order.
//
// Stages are kept in topological order, so a stage's producers always come before it.
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/graph_file.h"
#include "engine/registry.h"
#include "engine/settings.h"

namespace graspflow {

/// What a full edge queue does with the next packet:
///   block        the producer does not start a frame whose output would not fit (backpressure);
///   drop_oldest  the oldest queued packet's frame is dropped to make room;
///   drop_newest  the new packet's frame is dropped.
enum class QueuePolicy { Block, DropOldest, DropNewest };
/// offline: the source waits for a free slot, nothing is dropped at admission.
/// realtime: the source runs at its own pace; a frame that finds the pipeline full is dropped.
enum class RunMode { Offline, Realtime };
/// drop_frame: a failed frame is counted and the run goes on. stop: the run drains and fails.
enum class ErrorPolicy { DropFrame, Stop };

const char* to_string(QueuePolicy p);
const char* to_string(RunMode m);
const char* to_string(ErrorPolicy p);

/// An edge: one output port feeding one input port, with its own bounded queue.
struct Edge {
  std::string name;  ///< "producer.port->consumer.port"
  int from_stage = -1;
  int from_port = -1;
  int to_stage = -1;
  int to_port = -1;
  int capacity = 1;  ///< packets held at most
  QueuePolicy policy = QueuePolicy::Block;
  int window = 1;  ///< the consumer reads this many most recent packets of the stream
  /// Real-time mode: a newer frame's packet waiting here supersedes the older frames' work at
  /// the consumer, which passes them without a call (StageStats::superseded).
  bool supersede = false;
};

struct StageNode {
  std::string name;
  const StageType* type = nullptr;
  Params params;
  Concurrency concurrency = Concurrency::Parallel;
  std::vector<int> input_edge;                ///< per input port; -1 if unconnected (optional)
  std::vector<std::vector<int>> output_edges;  ///< per output port, every edge it feeds
  SourceLocation where;
  /// The part of a split graph the stage runs in, as the file names it (`process:`); empty
  /// when it names none (split/plan.h: such a stage is in the part `main`).
  std::string process;
  SourceLocation process_where;
};

/// The graph file's `pipeline:` section (docs/graph-files.md).
struct PipelineSettings {
  int depth = 4;
  int workers = 2;
  int prefetch = 4;
  RunMode mode = RunMode::Offline;
  ErrorPolicy on_error = ErrorPolicy::Stop;
  static void declare(SettingList<PipelineSettings>& s);
};

/// An input's queue, written beside its `from:`.
struct EdgeSettings {
  int window = 1;
  int capacity = 0;  ///< 0: the pipeline depth
  QueuePolicy policy = QueuePolicy::Block;
  bool supersede = false;
  static void declare(SettingList<EdgeSettings>& s);
};

struct Graph {
  std::string file;
  std::string name;
  PipelineSettings pipeline;
  /// Every registered section (StageRegistry::add_section), as the file wrote it or at its
  /// defaults; what they mean is their registrant's business.
  std::shared_ptr<const std::map<std::string, Params>> sections;
  std::vector<StageNode> stages;  ///< topological order; stages[source] has no inputs
  std::vector<Edge> edges;
  int source = -1;
  /// Stage types made for this graph alone, which its nodes point to: the ends of the links
  /// between the parts of a split graph (split/part_graph.h).
  std::vector<std::shared_ptr<const StageType>> own_types;

  int stage_index(const std::string& name) const;
  /// The registered section `name`; throws std::logic_error for one nobody registered.
  const Params& section(const std::string& name) const;
};

std::optional<Graph> build_graph(const GraphFile& file, const StageRegistry& registry,
                                 Diagnostics& diags);

/// read_graph_file, apply_overrides and build_graph in one.
std::optional<Graph> load_graph(const std::string& path, const Overrides& overrides,
                                const StageRegistry& registry, Diagnostics& diags);

}  // namespace graspflow
