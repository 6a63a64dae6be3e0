#include "engine/graph.h"

#include <algorithm>
#include <cctype>
#include <functional>
#include <map>

namespace graspflow {

const char* to_string(QueuePolicy p) {
  switch (p) {
    case QueuePolicy::Block: return "block";
    case QueuePolicy::DropOldest: return "drop_oldest";
    case QueuePolicy::DropNewest: return "drop_newest";
  }
  return "?";
}
const char* to_string(RunMode m) { return m == RunMode::Offline ? "offline" : "realtime"; }
const char* to_string(ErrorPolicy p) { return p == ErrorPolicy::Stop ? "stop" : "drop_frame"; }

int Graph::stage_index(const std::string& name) const {
  for (size_t i = 0; i < stages.size(); ++i)
    if (stages[i].name == name) return static_cast<int>(i);
  return -1;
}

const Params& Graph::section(const std::string& name) const {
  if (sections)
    if (auto it = sections->find(name); it != sections->end()) return it->second;
  throw std::logic_error("no graph-file section '" + name + "' is registered");
}

void PipelineSettings::declare(SettingList<PipelineSettings>& s) {
  s.add(&PipelineSettings::depth, "depth", "frames", "frames past the source at once").range(1, 64);
  s.add(&PipelineSettings::workers, "workers", "threads", "threads that run the stages (offline also the source)")
      .range(1, 64);
  s.add_choice(&PipelineSettings::mode, "mode",
               "offline: the source waits for a free slot; realtime: it drops at admission",
               {{"offline", RunMode::Offline}, {"realtime", RunMode::Realtime}});
  s.add_choice(&PipelineSettings::on_error, "on_error", "what a stage's failure on a frame does",
               {{"stop", ErrorPolicy::Stop}, {"drop_frame", ErrorPolicy::DropFrame}});
  s.add(&PipelineSettings::prefetch, "prefetch", "frames", "offline: frames the source may make ahead of admission")
      .range(0, 64);
}

void EdgeSettings::declare(SettingList<EdgeSettings>& s) {
  s.add(&EdgeSettings::window, "window", "packets", "the consumer reads the last N packets of the stream").range(1, 64);
  s.add(&EdgeSettings::capacity, "capacity", "packets",
        "packets the edge's queue holds at most (default: the pipeline depth)")
      .range(1, 1024);
  s.add_choice(&EdgeSettings::policy, "policy", "what a full queue does",
               {{"block", QueuePolicy::Block}, {"drop_oldest", QueuePolicy::DropOldest},
                {"drop_newest", QueuePolicy::DropNewest}});
  s.add(&EdgeSettings::supersede, "supersede", "",
        "real-time mode: when a newer frame is ready for the consumer, it passes the older ones here without a call "
        "(counted superseded)");
}

namespace {

size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diag = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] != b[j - 1])});
      diag = up;
    }
  }
  return row[b.size()];
}

std::string suggestion(const std::string& word, const std::vector<std::string>& known) {
  std::string best;
  size_t best_d = 4;
  for (const auto& k : known) {
    size_t d = edit_distance(word, k);
    if (d < best_d) best_d = d, best = k;
  }
  return best.empty() ? "" : "; did you mean '" + best + "'?";
}

std::string names_of(const std::vector<PortSpec>& ports) {
  std::string out;
  for (const auto& p : ports) out += (out.empty() ? "" : ", ") + p.name;
  return out.empty() ? "none" : out;
}

std::vector<std::string> names_of(const std::vector<ParamSpec>& specs) {
  std::vector<std::string> out;
  for (const auto& p : specs) out.push_back(p.name);
  return out;
}

/// `written` checked against `specs` through the one parser: every declared setting, at its
/// default where not written. `what` names the owner in messages ("stage 'flow'"), `kind`
/// what its keys are ("flow.dis has no parameter").
Params read_written(const std::vector<ParamSpec>& specs, const WrittenSettings& written, const std::string& what,
                    const std::string& kind, Diagnostics& diags) {
  Params params = Params::defaults(specs);
  for (const WrittenSetting& w : written) {
    const auto spec = std::find_if(specs.begin(), specs.end(), [&](const ParamSpec& p) { return p.name == w.name; });
    if (spec == specs.end()) {
      diags.error(w.name_where, what + ": " + kind + " '" + w.name + "'" + suggestion(w.name, names_of(specs)));
      continue;
    }
    if (auto v = parse_param(*spec, w.value.text))
      params.set(w.name, *v);
    else
      diags.error(w.value.where, what + ": " + v.message());
  }
  return params;
}

/// Step 1: the pipeline section and every registered one; a section nobody registered is an error.
void read_sections(const GraphFile& file, const StageRegistry& registry, Graph& g, Diagnostics& diags) {
  std::vector<std::string> known{"graph", "pipeline", "stages"};
  for (const SectionType* t : registry.sections()) known.push_back(t->name);
  auto sections = std::make_shared<std::map<std::string, Params>>();
  for (const SectionType* t : registry.sections()) (*sections)[t->name] = Params::defaults(t->params);
  Params pipeline = Params::defaults(settings_of<PipelineSettings>().specs());
  for (const SectionSpec& spec : file.sections) {
    if (spec.name == "pipeline") {
      pipeline = read_written(settings_of<PipelineSettings>().specs(), spec.settings, "pipeline", "no setting", diags);
      continue;
    }
    const SectionType* type = registry.find_section(spec.name);
    if (!type) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      // A --set whose target is neither a stage nor a section lands here too.
      const bool from_command_line = spec.where.line == 0;
      diags.error(spec.where, (from_command_line ? "no stage '" + spec.name + "' in " + file.file + ", nor a section"
                                                 : "unknown section '" + spec.name + "'") +
                                  suggestion(spec.name, known) + " (a graph file has: " + list + ")");
      continue;
    }
    Params p = read_written(type->params, spec.settings, spec.name, "no setting", diags);
    if (Status st = type->check(p); !st.is_ok()) diags.error(spec.where, spec.name + ": " + st.message());
    (*sections)[spec.name] = std::move(p);
  }
  g.pipeline = read_settings<PipelineSettings>(pipeline);
  g.sections = std::move(sections);
}

/// A part's name goes into LCM channel names and file names: kept to [A-Za-z0-9_-].
bool is_part_name(const std::string& name) {
  if (name.empty() || name.size() > 64) return false;
  for (char c : name)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-') return false;
  return true;
}

/// Step 2: one node per stage, in file order, its parameters checked against its contract.
std::vector<StageNode> make_stages(const GraphFile& file, const StageRegistry& registry, const Graph& g,
                                   Diagnostics& diags) {
  std::vector<std::string> type_names;
  for (const auto* t : registry.all()) type_names.push_back(t->contract.type);
  std::vector<StageNode> nodes;
  for (const auto& spec : file.stages) {
    StageNode node;
    node.name = spec.name;
    node.where = spec.where;
    node.type = registry.find(spec.type.text);
    const std::string what = "stage '" + spec.name + "'";
    node.process = spec.process.text;
    node.process_where = spec.process.where;
    if (!spec.process.text.empty() && !is_part_name(spec.process.text))
      diags.error(spec.process.where, what + ": process '" + spec.process.text +
                                          "': a process is named by letters, digits, '_' and '-'");
    if (!node.type) {
      diags.error(spec.type.where, what + ": unknown stage type '" + spec.type.text + "'" +
                                       suggestion(spec.type.text, type_names) + " (graspflow stages lists them)");
    } else {
      const Contract& c = node.type->contract;
      const size_t errors_before = diags.size();
      node.params = read_written(c.params, spec.params, what, c.type + " has no parameter", diags);
      if (diags.size() == errors_before)
        if (Status st = c.check(node.params); !st.is_ok()) diags.error(spec.where, what + ": " + st.message());
      node.params.set_surroundings({file.name, spec.name, g.sections});
      node.concurrency = c.concurrency;
      if (!c.serial_param.empty() && std::get<bool>(*node.params.find(c.serial_param)))
        node.concurrency = Concurrency::Serial;
      node.input_edge.assign(c.inputs.size(), -1);
      node.output_edges.resize(c.outputs.size());
    }
    nodes.push_back(std::move(node));
  }
  return nodes;
}

/// Step 3: the edges, in file order, with every port and type check.
void connect(const GraphFile& file, std::vector<StageNode>& nodes, Graph& g, Diagnostics& diags) {
  std::map<std::string, int> index;
  for (size_t i = 0; i < file.stages.size(); ++i) index[file.stages[i].name] = static_cast<int>(i);
  for (size_t si = 0; si < file.stages.size(); ++si) {
    const StageSpec& spec = file.stages[si];
    StageNode& consumer = nodes[si];
    const std::string what = "stage '" + spec.name + "'";
    for (const auto& in : spec.inputs) {
      const std::string port_what = what + " input '" + in.port + "'";
      const PortSpec* to = nullptr;
      if (consumer.type) {
        to = consumer.type->contract.find_input(in.port);
        if (!to) {
          diags.error(in.where, what + ": " + consumer.type->contract.type + " has no input '" + in.port +
                                    "' (inputs: " + names_of(consumer.type->contract.inputs) + ")");
        }
      }
      auto producer_it = index.find(in.from_stage);
      if (producer_it == index.end()) {
        diags.error(in.from_where, port_what + ": no stage '" + in.from_stage + "'");
        continue;
      }
      StageNode& producer = nodes[producer_it->second];
      const PortSpec* from = nullptr;
      if (producer.type) {
        from = producer.type->contract.find_output(in.from_port);
        if (!from)
          diags.error(in.from_where, port_what + ": stage '" + producer.name + "' (" + producer.type->contract.type +
                                         ") has no output '" + in.from_port +
                                         "' (outputs: " + names_of(producer.type->contract.outputs) + ")");
      }
      if (to && from && !to->type.is_any() && to->type.index != from->type.index) {
        diags.error(in.from_where, port_what + " takes " + to->type.name + " but " + in.from_stage + "." +
                                       in.from_port + " gives " + from->type.name);
      }
      const auto queue = read_settings<EdgeSettings>(
          read_written(settings_of<EdgeSettings>().specs(), in.queue, port_what, "no queue setting", diags));
      Edge e;
      e.name = in.from_stage + "." + in.from_port + "->" + spec.name + "." + in.port;
      e.window = queue.window;
      e.capacity = queue.capacity < 1 ? g.pipeline.depth : queue.capacity;
      e.policy = queue.policy;
      e.supersede = queue.supersede;
      if (!to || !from) continue;
      e.from_stage = producer_it->second;
      e.from_port = producer.type->contract.output_index(in.from_port);
      e.to_stage = static_cast<int>(si);
      e.to_port = consumer.type->contract.input_index(in.port);
      consumer.input_edge[e.to_port] = static_cast<int>(g.edges.size());
      producer.output_edges[e.from_port].push_back(static_cast<int>(g.edges.size()));
      g.edges.push_back(std::move(e));
    }
    if (consumer.type) {
      for (const PortSpec& port : consumer.type->contract.inputs) {
        bool written = std::any_of(spec.inputs.begin(), spec.inputs.end(),
                                   [&](const InputSpec& i) { return i.port == port.name; });
        if (!port.optional && !written)
          diags.error(spec.where, what + ": required input '" + port.name + "' (" + port.type.name +
                                      ") is not connected");
      }
    }
  }
}

/// Step 4: exactly one source, the stage the engine admits frames from; its index, or -1.
int find_source(const GraphFile& file, const std::vector<StageNode>& nodes, bool other_errors, Diagnostics& diags) {
  std::vector<int> sources;
  for (size_t i = 0; i < nodes.size(); ++i)
    if (nodes[i].type && nodes[i].type->contract.is_source()) sources.push_back(static_cast<int>(i));
  if (file.stages.empty()) {
    diags.error({file.file, 1, 1}, "the graph has no stages");
  } else if (sources.empty() && !other_errors) {
    diags.error({file.file, 1, 1}, "the graph has no source (a stage type without inputs)");
  } else if (sources.size() > 1) {
    for (size_t k = 1; k < sources.size(); ++k)
      diags.error(nodes[sources[k]].where, "stage '" + nodes[sources[k]].name +
                                               "': a second source; a graph has exactly one (the first is '" +
                                               nodes[sources[0]].name + "')");
  }
  return sources.empty() ? -1 : sources[0];
}

/// Step 5: the stages in topological order (Kahn), or an error naming a cycle.
bool order_stages(std::vector<StageNode>& nodes, int source, Graph& g, Diagnostics& diags) {
  const size_t n = nodes.size();
  std::vector<int> indegree(n, 0);
  std::vector<std::vector<int>> next(n);
  for (const auto& e : g.edges) {
    ++indegree[e.to_stage];
    next[e.from_stage].push_back(e.to_stage);
  }
  std::vector<int> order;
  for (size_t i = 0; i < n; ++i)
    if (indegree[i] == 0) order.push_back(static_cast<int>(i));
  for (size_t k = 0; k < order.size(); ++k)
    for (int m : next[order[k]])
      if (--indegree[m] == 0) order.push_back(m);
  if (order.size() != n) {
    // Walk back along unresolved inputs from a stage on the cycle until a stage repeats.
    int start = 0;
    while (indegree[start] == 0) ++start;
    std::vector<int> path{start};
    std::vector<int> seen_at(n, -1);
    seen_at[start] = 0;
    for (;;) {
      int cur = path.back(), prev = -1;
      for (const auto& e : g.edges)
        if (e.to_stage == cur && indegree[e.from_stage] > 0) prev = e.from_stage;
      if (seen_at[prev] >= 0) {
        std::vector<int> cycle(path.begin() + seen_at[prev], path.end());
        std::reverse(cycle.begin(), cycle.end());
        // Start the report at the stage written first in the file.
        std::rotate(cycle.begin(), std::min_element(cycle.begin(), cycle.end()), cycle.end());
        std::string text;
        for (int c : cycle) text += nodes[c].name + " -> ";
        text += nodes[cycle.front()].name;
        diags.error(nodes[cycle.front()].where, "stage '" + nodes[cycle.front()].name + "' is on a cycle: " + text);
        return false;
      }
      seen_at[prev] = static_cast<int>(path.size());
      path.push_back(prev);
    }
  }
  std::vector<int> position(n);
  for (size_t k = 0; k < n; ++k) position[order[k]] = static_cast<int>(k);
  for (auto& e : g.edges) {
    e.from_stage = position[e.from_stage];
    e.to_stage = position[e.to_stage];
  }
  for (int i : order) g.stages.push_back(std::move(nodes[i]));
  g.source = position[source];
  return true;
}

}  // namespace

std::optional<Graph> build_graph(const GraphFile& file, const StageRegistry& registry, Diagnostics& diags) {
  const size_t errors_before = diags.size();
  Graph g;
  g.file = file.file;
  g.name = file.name;
  read_sections(file, registry, g, diags);
  std::vector<StageNode> nodes = make_stages(file, registry, g, diags);
  connect(file, nodes, g, diags);
  const int source = find_source(file, nodes, diags.size() != errors_before, diags);
  if (diags.size() != errors_before) return std::nullopt;
  if (!order_stages(nodes, source, g, diags)) return std::nullopt;
  return g;
}

std::optional<Graph> load_graph(const std::string& path, const Overrides& overrides,
                                const StageRegistry& registry, Diagnostics& diags) {
  GraphFile file = read_graph_file(path, diags);
  if (!diags.empty()) return std::nullopt;
  apply_overrides(file, overrides, diags);
  auto graph = build_graph(file, registry, diags);
  if (!diags.empty()) return std::nullopt;
  return graph;
}

}  // namespace graspflow
