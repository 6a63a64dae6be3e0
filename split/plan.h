// A graph split over processes: which part runs each stage, and the links between the parts.
//
// A graph file may place stages in named parts (`process: perception`); a stage that names
// none is in the part `main`. The whole graph is loaded and checked as one, then planned:
// every edge from a stage of one part to a stage of another becomes a crossing port of the
// link between the two parts, and the port's type must have an LCM codec that decodes
// (stages/lcm_codec.h). The parts must feed each other in one direction only (no part sends to
// a part that sends, directly or not, back to it), so the part that runs the graph's source
// receives nothing and every other part gets its frames from the parts before it.
//
// `graspflow run GRAPH --process NAME` runs one part (split/part_graph.h); without
// --process the whole graph runs in one process, the placements ignored. How the frames, the
// order and the depth are kept across the links: docs/graph-files.md, "A graph split over
// processes".
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "engine/diagnostics.h"
#include "engine/graph.h"

namespace graspflow::split {

/// The part of a stage whose file names no `process:`.
inline constexpr const char* kDefaultPart = "main";

/// A producer's output that stages of another part read.
struct CrossingPort {
  int stage = -1;    ///< in the whole graph
  int port = -1;
  std::string name;  ///< "capture.left": the producer and its port, as the graph file writes it
  PortType type;
  /// When the port need not cross on a frame: every stage of the receiving part that reads it
  /// (directly, without a window) would be skipped there, because one of its gating inputs
  /// comes from a port of this link that carries nothing on that frame, or from a stage of the
  /// receiving part that such a port skips in turn. Per reader, the indices (into Link::ports)
  /// of the ports any one of which, empty, skips it. Empty when some reader reads a window or
  /// cannot be told skipped from this link alone: then the port always crosses.
  std::vector<std::vector<int>> readers_skipped_by;
};

/// The frames one part sends another: one graspflow_msgs.part_frame_t per frame on `channel`,
/// the receiver's grants back on `credit_channel`.
struct Link {
  std::string from, to;
  std::vector<CrossingPort> ports;  ///< in the whole graph's stage order, then port order
  std::string channel;              ///< PREFIX/GRAPH/FROM/TO
  std::string credit_channel;       ///< channel + "/credit"
};

struct SplitPlan {
  std::vector<std::string> parts;  ///< the source's part first, then in the order frames flow
  std::vector<std::string> part_of;  ///< per stage of the whole graph
  std::vector<Link> links;           ///< ordered by sender, then receiver, as `parts`

  bool is_split() const { return parts.size() > 1; }
  bool has_part(const std::string& part) const;
  /// The links into `part` and out of it.
  std::vector<const Link*> links_into(const std::string& part) const;
  std::vector<const Link*> links_from(const std::string& part) const;
  /// The stages of the whole graph that `part` runs, in topological order.
  std::vector<int> stages_of(const std::string& part) const;
};

/// The parts and links of `graph`. Errors, each at the place in the file it concerns: a
/// crossing port whose type no codec decodes (naming the edge and the types that cross), parts
/// that feed each other in a cycle.
std::optional<SplitPlan> plan_split(const Graph& graph, const std::string& channel_prefix, Diagnostics& diags);

}  // namespace graspflow::split
