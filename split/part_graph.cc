#include "split/part_graph.h"

#include <map>

#include "bus/lcm_section.h"
#include "engine/registry.h"
#include "split/link.h"

namespace graspflow::split {

void SplitSettings::declare(SettingList<SplitSettings>& s) {
  s.add(&SplitSettings::channel_prefix, "channel_prefix", "",
        "the links' LCM channels are PREFIX/GRAPH/FROM/TO (frames) and PREFIX/GRAPH/FROM/TO/credit (grants)");
  s.add(&SplitSettings::window, "window", "frames",
        "frames a receiving part grants each link beyond those it has taken in; 0: the pipeline's depth")
      .range(0, 1024);
  s.add(&SplitSettings::timeout_s, "timeout_s", "s",
        "a link silent this long without its end fails the run (a sender: without a grant)")
      .range(0.1, 1e6);
  s.add(&SplitSettings::image_encoding, "image_encoding", "", "how images cross between parts")
      .one_of({"bgr8", "png", "jpeg"});
}

SplitSettings SplitSettings::of(const Graph& graph) { return read_settings<SplitSettings>(graph.section("split")); }

std::optional<SplitPlan> plan_of(const Graph& graph, Diagnostics& diags) {
  return plan_split(graph, SplitSettings::of(graph).channel_prefix, diags);
}

namespace {

/// A stage node of a type made for this graph alone, kept alive by the graph.
StageNode own_node(Graph& g, const std::string& name, Contract contract, std::function<std::unique_ptr<Stage>()> create,
                   const SourceLocation& where) {
  auto type = std::make_shared<StageType>(StageType{std::move(contract), std::move(create)});
  StageNode n;
  n.name = name;
  n.type = type.get();
  n.concurrency = type->contract.concurrency;
  n.where = where;
  n.params.set_surroundings({g.name, name, g.sections});
  n.input_edge.assign(type->contract.inputs.size(), -1);
  n.output_edges.resize(type->contract.outputs.size());
  g.own_types.push_back(std::move(type));
  return n;
}

int add_edge(Graph& g, Edge e) {
  const int index = static_cast<int>(g.edges.size());
  g.stages[e.from_stage].output_edges[e.from_port].push_back(index);
  g.stages[e.to_stage].input_edge[e.to_port] = index;
  g.edges.push_back(std::move(e));
  return index;
}

}  // namespace

std::optional<Graph> part_graph(const Graph& whole, const SplitPlan& plan, const std::string& part, Diagnostics& diags) {
  const SourceLocation file_start{whole.file, 1, 1};
  if (!plan.has_part(part)) {
    std::string list;
    for (const auto& p : plan.parts) list += (list.empty() ? "" : ", ") + p;
    diags.error(file_start, "--process " + part + ": graph '" + whole.name + "' has no such part (its parts: " + list + ")");
    return std::nullopt;
  }
  const SplitSettings settings = SplitSettings::of(whole);
  LinkEnd end;
  end.graph = whole.name;
  end.part = part;
  end.url = bus::LcmSection::of(whole).url;
  end.window = settings.window > 0 ? settings.window : whole.pipeline.depth;
  end.timeout_s = settings.timeout_s;
  end.image_encoding = settings.image_encoding;
  end.realtime = whole.pipeline.mode == RunMode::Realtime;

  Graph g;
  g.file = whole.file;
  g.name = whole.name + "/" + part;
  g.pipeline = whole.pipeline;
  g.sections = whole.sections;

  std::map<int, int> index_of;  // whole graph's stage -> this graph's
  std::map<std::string, int> received_port;  // crossing port name -> part.receive's output
  const auto into = plan.links_into(part);
  if (!into.empty()) {
    std::vector<Link> links;
    std::string from;
    for (const Link* l : into) {
      links.push_back(*l);
      from += (from.empty() ? "" : "+") + l->from;
    }
    Contract c = PartReceive::contract_for(links);
    for (size_t i = 0; i < c.outputs.size(); ++i) received_port[c.outputs[i].name] = static_cast<int>(i);
    g.stages.push_back(own_node(
        g, "from:" + from, std::move(c), [links, end] { return std::make_unique<PartReceive>(links, end); }, file_start));
    g.source = 0;
  }
  for (int i : plan.stages_of(part)) {
    StageNode n = whole.stages[i];
    n.input_edge.assign(n.input_edge.size(), -1);
    for (auto& out : n.output_edges) out.clear();
    index_of[i] = static_cast<int>(g.stages.size());
    if (i == whole.source) g.source = index_of[i];
    g.stages.push_back(std::move(n));
  }
  const auto from_part = plan.links_from(part);
  std::vector<int> send_node;
  for (const Link* l : from_part) {
    Link link = *l;
    send_node.push_back(static_cast<int>(g.stages.size()));
    g.stages.push_back(own_node(
        g, "to:" + l->to, PartSend::contract_for(link), [link, end] { return std::make_unique<PartSend>(link, end); },
        file_start));
  }
  for (const StageNode& n : g.stages)
    if (n.name.find(':') != std::string::npos && whole.stage_index(n.name) >= 0) {
      diags.error(whole.stages[whole.stage_index(n.name)].where,
                  "stage name '" + n.name + "' is the name of a link's end in this split graph: rename the stage");
      return std::nullopt;
    }

  for (const Edge& e : whole.edges) {
    const bool from_here = plan.part_of[e.from_stage] == part;
    const bool to_here = plan.part_of[e.to_stage] == part;
    if (!to_here) continue;  // the sends below carry it, once per producer port and part
    Edge copy = e;
    copy.to_stage = index_of.at(e.to_stage);
    if (from_here) {
      copy.from_stage = index_of.at(e.from_stage);
    } else {
      const StageNode& producer = whole.stages[e.from_stage];
      copy.from_stage = 0;
      copy.from_port = received_port.at(producer.name + "." + producer.type->contract.outputs[e.from_port].name);
    }
    add_edge(g, std::move(copy));
  }
  for (size_t k = 0; k < from_part.size(); ++k) {
    const Link& l = *from_part[k];
    for (size_t p = 0; p < l.ports.size(); ++p) {
      Edge e;
      e.name = l.ports[p].name + "->" + g.stages[send_node[k]].name;
      e.from_stage = index_of.at(l.ports[p].stage);
      e.from_port = l.ports[p].port;
      e.to_stage = send_node[k];
      e.to_port = static_cast<int>(p);
      e.capacity = whole.pipeline.depth;
      add_edge(g, std::move(e));
    }
  }
  return g;
}

}  // namespace graspflow::split

GRASPFLOW_REGISTER_SECTION("split", graspflow::split::SplitSettings,
                           "the links between the parts of a graph split over processes")
