#include "engine/graph.h"

#include <algorithm>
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

const std::vector<ParamSpec>& pipeline_settings_specs() {
  static const std::vector<ParamSpec> specs = [] {
    std::vector<ParamSpec> s(5);
    s[0] = {"depth", ParamType::Int, int64_t{4}, 1, 64, {}, "frames",
            "frames past the source at once"};
    s[1] = {"workers", ParamType::Int, int64_t{2}, 1, 64, {}, "threads",
            "worker threads for the stages after the source"};
    s[2] = {"mode", ParamType::String, std::string("offline"), {}, {}, {"offline", "realtime"}, "",
            "offline: the source waits for a free slot; realtime: it drops at admission"};
    s[3] = {"on_error", ParamType::String, std::string("stop"), {}, {}, {"stop", "drop_frame"}, "",
            "what a stage's failure on a frame does"};
    s[4] = {"prefetch", ParamType::Int, int64_t{4}, 0, 64, {}, "frames",
            "offline: frames the source may make ahead of admission"};
    return s;
  }();
  return specs;
}

const std::vector<ParamSpec>& lcm_settings_specs() {
  static const std::vector<ParamSpec> specs = [] {
    std::vector<ParamSpec> s(3);
    s[0] = {"url", ParamType::String, std::string(LcmSettings{}.url), {}, {}, {}, "",
            "the LCM URL of every LCM stage that names none (ttl=0: this machine only)"};
    s[1] = {"stats_channel", ParamType::String, std::string(), {}, {}, {}, "",
            "publish the run's metrics on this channel (pipeline_stats_t); empty: not at all"};
    s[2] = {"stats_hz", ParamType::Double, 2.0, 0.1, 100.0, {}, "Hz", "how often the metrics are published"};
    return s;
  }();
  return specs;
}

const std::vector<ParamSpec>& edge_settings_specs() {
  static const std::vector<ParamSpec> specs = [] {
    std::vector<ParamSpec> s(3);
    s[0] = {"window", ParamType::Int, int64_t{1}, 1, 64, {}, "packets",
            "the consumer reads the last N packets of the stream"};
    s[1] = {"capacity", ParamType::Int, int64_t{0}, 1, 1024, {}, "packets",
            "packets the edge's queue holds at most (default: the pipeline depth)"};
    s[2] = {"policy", ParamType::String, std::string("block"), {}, {},
            {"block", "drop_oldest", "drop_newest"}, "", "what a full queue does"};
    return s;
  }();
  return specs;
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

/// Reads one setting through the shared parser; the default when not written.
template <class T>
T setting(const std::optional<Written>& written, const ParamSpec& spec, const std::string& what,
          Diagnostics& diags) {
  if (!written) return std::get<T>(spec.default_value);
  std::string error;
  auto v = parse_param(spec, written->text, error);
  if (!v) {
    diags.error(written->where, what + ": " + error);
    return std::get<T>(spec.default_value);
  }
  return std::get<T>(*v);
}

QueuePolicy policy_from(const std::string& s) {
  if (s == "drop_oldest") return QueuePolicy::DropOldest;
  if (s == "drop_newest") return QueuePolicy::DropNewest;
  return QueuePolicy::Block;
}

}  // namespace

std::optional<Graph> build_graph(const GraphFile& file, const StageRegistry& registry,
                                 Diagnostics& diags) {
  const size_t errors_before = diags.size();
  Graph g;
  g.file = file.file;
  g.name = file.name;
  const auto& ls = lcm_settings_specs();
  g.lcm.url = setting<std::string>(file.lcm.url, ls[0], "lcm", diags);
  g.lcm.stats_channel = setting<std::string>(file.lcm.stats_channel, ls[1], "lcm", diags);
  g.lcm.stats_hz = setting<double>(file.lcm.stats_hz, ls[2], "lcm", diags);

  const auto& ps = pipeline_settings_specs();
  g.pipeline.depth = static_cast<int>(setting<int64_t>(file.pipeline.depth, ps[0], "pipeline", diags));
  g.pipeline.workers = static_cast<int>(setting<int64_t>(file.pipeline.workers, ps[1], "pipeline", diags));
  g.pipeline.prefetch = static_cast<int>(setting<int64_t>(file.pipeline.prefetch, ps[4], "pipeline", diags));
  g.pipeline.mode = setting<std::string>(file.pipeline.mode, ps[2], "pipeline", diags) == "realtime"
                        ? RunMode::Realtime
                        : RunMode::Offline;
  g.pipeline.on_error = setting<std::string>(file.pipeline.on_error, ps[3], "pipeline", diags) ==
                                "drop_frame"
                            ? ErrorPolicy::DropFrame
                            : ErrorPolicy::Stop;

  std::vector<std::string> type_names;
  for (const auto* t : registry.all()) type_names.push_back(t->contract.type);

  // Stages in file order first; reordered topologically once every edge is known.
  std::vector<StageNode> nodes;
  std::map<std::string, int> index;
  for (const auto& spec : file.stages) {
    StageNode node;
    node.name = spec.name;
    node.where = spec.where;
    node.type = registry.find(spec.type.text);
    const std::string what = "stage '" + spec.name + "'";
    if (!node.type) {
      diags.error(spec.type.where, what + ": unknown stage type '" + spec.type.text + "'" +
                                       suggestion(spec.type.text, type_names) +
                                       " (graspflow stages lists them)");
    } else {
      const Contract& c = node.type->contract;
      node.params = Params::defaults(c.params);
      node.params.set_surroundings({file.name, spec.name, g.lcm.url});
      std::vector<std::string> param_names;
      for (const auto& p : c.params) param_names.push_back(p.name);
      for (size_t i = 0; i < spec.params.size(); ++i) {
        const auto& [name, value] = spec.params[i];
        const ParamSpec* p = c.find_param(name);
        if (!p) {
          diags.error(spec.param_where[i], what + ": " + c.type + " has no parameter '" + name + "'" +
                                               suggestion(name, param_names));
          continue;
        }
        std::string error;
        if (auto v = parse_param(*p, value.text, error))
          node.params.set(name, *v);
        else
          diags.error(value.where, what + ": " + error);
      }
      node.concurrency = c.concurrency;
      if (!c.serial_param.empty() && node.params.get_bool(c.serial_param))
        node.concurrency = Concurrency::Serial;
      node.input_edge.assign(c.inputs.size(), -1);
      node.output_edges.resize(c.outputs.size());
    }
    index[spec.name] = static_cast<int>(nodes.size());
    nodes.push_back(std::move(node));
  }

  // Edges, in file order, with every port and type check.
  const auto& es = edge_settings_specs();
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
          diags.error(in.where, what + ": " + consumer.type->contract.type + " has no input '" +
                                    in.port + "' (inputs: " + names_of(consumer.type->contract.inputs) + ")");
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
          diags.error(in.from_where, port_what + ": stage '" + producer.name + "' (" +
                                         producer.type->contract.type + ") has no output '" + in.from_port +
                                         "' (outputs: " + names_of(producer.type->contract.outputs) + ")");
      }
      if (to && from && !to->type.is_any() && to->type.index != from->type.index) {
        diags.error(in.from_where, port_what + " takes " + to->type.name + " but " + in.from_stage +
                                       "." + in.from_port + " gives " + from->type.name);
      }
      Edge e;
      e.name = in.from_stage + "." + in.from_port + "->" + spec.name + "." + in.port;
      e.window = static_cast<int>(setting<int64_t>(in.window, es[0], port_what, diags));
      e.capacity = in.capacity ? static_cast<int>(setting<int64_t>(in.capacity, es[1], port_what, diags))
                               : g.pipeline.depth;
      if (e.capacity < 1) e.capacity = g.pipeline.depth;
      e.policy = policy_from(setting<std::string>(in.policy, es[2], port_what, diags));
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
      for (size_t p = 0; p < consumer.input_edge.size(); ++p) {
        const PortSpec& port = consumer.type->contract.inputs[p];
        bool written = std::any_of(spec.inputs.begin(), spec.inputs.end(),
                                   [&](const InputSpec& i) { return i.port == port.name; });
        if (!port.optional && !written)
          diags.error(spec.where, what + ": required input '" + port.name + "' (" + port.type.name +
                                      ") is not connected");
      }
    }
  }

  // Exactly one source: the stage the engine admits frames from.
  std::vector<int> sources;
  for (size_t i = 0; i < nodes.size(); ++i)
    if (nodes[i].type && nodes[i].type->contract.is_source()) sources.push_back(static_cast<int>(i));
  if (file.stages.empty()) {
    diags.error({file.file, 1, 1}, "the graph has no stages");
  } else if (sources.empty() && diags.size() == errors_before) {
    diags.error({file.file, 1, 1}, "the graph has no source (a stage type without inputs)");
  } else if (sources.size() > 1) {
    for (size_t k = 1; k < sources.size(); ++k)
      diags.error(nodes[sources[k]].where, "stage '" + nodes[sources[k]].name +
                                               "': a second source; a graph has exactly one (the first is '" +
                                               nodes[sources[0]].name + "')");
  }

  if (diags.size() != errors_before) return std::nullopt;

  // Topological order (Kahn); what is left over lies on a cycle.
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
        diags.error(nodes[cycle.front()].where, "stage '" + nodes[cycle.front()].name +
                                                    "' is on a cycle: " + text);
        break;
      }
      seen_at[prev] = static_cast<int>(path.size());
      path.push_back(prev);
    }
    return std::nullopt;
  }

  std::vector<int> position(n);
  for (size_t k = 0; k < n; ++k) position[order[k]] = static_cast<int>(k);
  for (auto& e : g.edges) {
    e.from_stage = position[e.from_stage];
    e.to_stage = position[e.to_stage];
  }
  for (int i : order) g.stages.push_back(std::move(nodes[i]));
  g.source = position[sources[0]];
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
