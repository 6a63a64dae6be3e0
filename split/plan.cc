#include "split/plan.h"

#include <algorithm>
#include <map>
#include <set>

#include "stages/lcm_codec.h"

namespace graspflow::split {

bool SplitPlan::has_part(const std::string& part) const {
  return std::find(parts.begin(), parts.end(), part) != parts.end();
}

std::vector<const Link*> SplitPlan::links_into(const std::string& part) const {
  std::vector<const Link*> out;
  for (const Link& l : links)
    if (l.to == part) out.push_back(&l);
  return out;
}

std::vector<const Link*> SplitPlan::links_from(const std::string& part) const {
  std::vector<const Link*> out;
  for (const Link& l : links)
    if (l.from == part) out.push_back(&l);
  return out;
}

std::vector<int> SplitPlan::stages_of(const std::string& part) const {
  std::vector<int> out;
  for (size_t i = 0; i < part_of.size(); ++i)
    if (part_of[i] == part) out.push_back(static_cast<int>(i));
  return out;
}

namespace {

/// The port types that can cross between parts, for the message of a port that cannot.
std::string crossing_types() {
  std::string list;
  for (const auto& c : vision::port_codecs())
    if (c.decode) list += (list.empty() ? "" : ", ") + c.port_type;
  return list;
}

/// The parts in the order frames flow, the source's first; false (and an error) on a cycle.
bool order_parts(const Graph& graph, SplitPlan& plan, const std::map<std::pair<std::string, std::string>, int>& edge_of,
                 Diagnostics& diags) {
  std::set<std::string> names(plan.part_of.begin(), plan.part_of.end());
  std::map<std::string, int> indegree;
  for (const auto& n : names) indegree[n] = 0;
  for (const auto& [pair, edge] : edge_of) ++indegree[pair.second];
  // Kahn's order, ties broken by the first stage of each part in the graph's own order, so that
  // the source's part (which receives nothing, see below) comes first.
  std::map<std::string, int> first_stage;
  for (size_t i = plan.part_of.size(); i-- > 0;) first_stage[plan.part_of[i]] = static_cast<int>(i);
  std::vector<std::string> ready;
  for (const auto& [n, d] : indegree)
    if (d == 0) ready.push_back(n);
  while (!ready.empty()) {
    auto next = std::min_element(ready.begin(), ready.end(),
                                 [&](const std::string& a, const std::string& b) { return first_stage[a] < first_stage[b]; });
    const std::string part = *next;
    ready.erase(next);
    plan.parts.push_back(part);
    for (const auto& [pair, edge] : edge_of)
      if (pair.first == part && --indegree[pair.second] == 0) ready.push_back(pair.second);
  }
  if (plan.parts.size() == names.size()) return true;
  // A cycle: name one edge on it, where the file writes it.
  for (const auto& [pair, edge] : edge_of)
    if (indegree[pair.first] > 0 && indegree[pair.second] > 0) {
      const Edge& e = graph.edges[edge];
      const StageNode& to = graph.stages[e.to_stage];
      diags.error(to.process_where.line ? to.process_where : to.where,
                  "stage '" + to.name + "': part '" + pair.second + "' reads " + e.name + " from part '" + pair.first +
                      "', which is fed, directly or not, by '" + pair.second +
                      "': the parts of a split graph must feed each other in one direction");
      return false;
    }
  return false;
}

/// Link::ports' readers_skipped_by, from the receiving part's stages and their gating inputs
/// (Contract PortSpec::skips_when_empty): the engine skips a stage when a gating input carries
/// nothing, and a skipped stage's outputs carry nothing, so emptiness spreads down the part.
void find_readers_skipped(const Graph& graph, const SplitPlan& plan, Link& link) {
  std::map<std::pair<int, int>, int> index;  // (stage, port) of the whole graph -> place in link.ports
  for (size_t k = 0; k < link.ports.size(); ++k) index[{link.ports[k].stage, link.ports[k].port}] = static_cast<int>(k);
  // Per stage of the receiving part: the link's ports any one of which, empty, skips it.
  std::map<int, std::set<int>> skipped_by;
  for (size_t s = 0; s < graph.stages.size(); ++s) {  // topological order: a stage's producers first
    if (plan.part_of[s] != link.to) continue;
    const StageNode& node = graph.stages[s];
    std::set<int>& mine = skipped_by[static_cast<int>(s)];
    for (size_t p = 0; p < node.input_edge.size(); ++p) {
      const int e = node.input_edge[p];
      if (e < 0 || !node.type->contract.inputs[p].skips_when_empty()) continue;
      const Edge& edge = graph.edges[static_cast<size_t>(e)];
      if (plan.part_of[edge.from_stage] == link.to) {
        const std::set<int>& theirs = skipped_by[edge.from_stage];
        mine.insert(theirs.begin(), theirs.end());
      } else if (auto it = index.find({edge.from_stage, edge.from_port}); it != index.end()) {
        mine.insert(it->second);
      }  // from another link: this link's sender cannot know
    }
  }
  for (CrossingPort& port : link.ports) {
    std::set<std::vector<int>> readers;
    bool always = false;
    for (const Edge& e : graph.edges) {
      if (e.from_stage != port.stage || e.from_port != port.port || plan.part_of[e.to_stage] != link.to) continue;
      const std::set<int>& by = skipped_by[e.to_stage];
      // A window reads this frame's packet on later frames too; a reader nothing skips, always.
      if (e.window > 1 || by.empty()) always = true;
      readers.insert(std::vector<int>(by.begin(), by.end()));
    }
    if (!always) port.readers_skipped_by.assign(readers.begin(), readers.end());
  }
}

}  // namespace

std::optional<SplitPlan> plan_split(const Graph& graph, const std::string& channel_prefix, Diagnostics& diags) {
  const size_t errors_before = diags.size();
  SplitPlan plan;
  for (const StageNode& s : graph.stages) plan.part_of.push_back(s.process.empty() ? kDefaultPart : s.process);

  // The crossing ports of each (from, to) pair, each producer port once per receiving part.
  std::map<std::pair<std::string, std::string>, std::vector<CrossingPort>> crossing;
  std::map<std::pair<std::string, std::string>, int> first_edge;  // for messages and the order
  for (size_t ei = 0; ei < graph.edges.size(); ++ei) {
    const Edge& e = graph.edges[ei];
    const std::string& from = plan.part_of[e.from_stage];
    const std::string& to = plan.part_of[e.to_stage];
    if (from == to) continue;
    const StageNode& producer = graph.stages[e.from_stage];
    const PortSpec& port = producer.type->contract.outputs[e.from_port];
    const auto key = std::make_pair(from, to);
    first_edge.emplace(key, static_cast<int>(ei));
    auto& ports = crossing[key];
    const bool known = std::any_of(ports.begin(), ports.end(), [&](const CrossingPort& c) {
      return c.stage == e.from_stage && c.port == e.from_port;
    });
    if (known) continue;
    const vision::PortCodec* codec = vision::find_port_codec(port.type.index);
    if (!codec || !codec->decode) {
      const StageNode& consumer = graph.stages[e.to_stage];
      diags.error(consumer.where, "stage '" + consumer.name + "' (part '" + to + "') reads " + producer.name + "." +
                                      port.name + " from part '" + from + "', but a " + port.type.name +
                                      " cannot cross between processes: no LCM message carries it back (types "
                                      "that can: " + crossing_types() + ")");
      continue;
    }
    ports.push_back({e.from_stage, e.from_port, producer.name + "." + port.name, port.type, {}});
  }
  if (diags.size() != errors_before) return std::nullopt;
  if (!order_parts(graph, plan, first_edge, diags)) return std::nullopt;
  // Every stage descends from the source, so a part that sends to the source's part would be
  // on a cycle; but a stage whose inputs are all optional and unconnected is not reached.
  const std::string& source_part = plan.part_of[graph.source];
  for (const auto& [key, edge] : first_edge)
    if (key.second == source_part) {
      const StageNode& to = graph.stages[graph.edges[edge].to_stage];
      diags.error(to.where, "stage '" + to.name + "': part '" + source_part + "' runs the graph's source (" +
                                graph.stages[graph.source].name + ") and cannot also read from part '" + key.first + "'");
      return std::nullopt;
    }
  plan.parts.erase(std::find(plan.parts.begin(), plan.parts.end(), source_part));
  plan.parts.insert(plan.parts.begin(), source_part);
  std::map<std::string, size_t> rank;
  for (size_t i = 0; i < plan.parts.size(); ++i) rank[plan.parts[i]] = i;
  for (auto& [key, ports] : crossing) {
    Link l;
    l.from = key.first;
    l.to = key.second;
    std::sort(ports.begin(), ports.end(), [](const CrossingPort& a, const CrossingPort& b) {
      return a.stage != b.stage ? a.stage < b.stage : a.port < b.port;
    });
    l.ports = std::move(ports);
    l.channel = channel_prefix + "/" + graph.name + "/" + l.from + "/" + l.to;
    l.credit_channel = l.channel + "/credit";
    find_readers_skipped(graph, plan, l);
    plan.links.push_back(std::move(l));
  }
  std::sort(plan.links.begin(), plan.links.end(), [&](const Link& a, const Link& b) {
    return rank[a.from] != rank[b.from] ? rank[a.from] < rank[b.from] : rank[a.to] < rank[b.to];
  });
  return plan;
}

}  // namespace graspflow::split
