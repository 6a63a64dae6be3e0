// The graph one process of a split graph runs (`graspflow run GRAPH --process NAME`).
//
// The part's own stages, in the whole graph's order, with their parameters and edges as the
// file wrote them; a `part.receive` source named `from:PARTS` in front when the part does not
// run the graph's source, whose outputs are the crossing ports it reads (edges from them keep
// the whole graph's names and queues); and a `part.send` sink named `to:PART` behind, per part
// it sends to (split/link.h). The graph file's `split:` section sets the links:
//
//   split: { channel_prefix: GRASPFLOW_PART, window: 0, timeout_s: 60, image_encoding: bgr8 }
#pragma once

#include <optional>
#include <string>

#include "engine/graph.h"
#include "engine/settings.h"
#include "split/plan.h"

namespace graspflow::split {

/// The graph file's `split:` section.
struct SplitSettings {
  std::string channel_prefix = "GRASPFLOW_PART";
  int window = 0;  ///< 0: the pipeline's depth
  double timeout_s = 60;
  std::string image_encoding = "bgr8";
  static void declare(SettingList<SplitSettings>& s);
  static SplitSettings of(const Graph& graph);
};

/// The parts of `graph` (plan_split with the graph's own channel prefix).
std::optional<SplitPlan> plan_of(const Graph& graph, Diagnostics& diags);

/// The graph that runs `part` of `whole`; an error when the plan has no such part.
std::optional<Graph> part_graph(const Graph& whole, const SplitPlan& plan, const std::string& part, Diagnostics& diags);

}  // namespace graspflow::split
