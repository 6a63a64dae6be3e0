#include "engine/graph_file.h"

#include <fstream>
#include <set>
#include <sstream>

namespace graspflow {

namespace {

class Reader {
 public:
  Reader(std::string file, Diagnostics& diags) : file_(std::move(file)), diags_(diags) {}

  SourceLocation at(const YAML::Node& node) const {
    const YAML::Mark m = node.Mark();
    return {file_, m.line + 1, m.column + 1};
  }

  void error(const YAML::Node& node, std::string message) { diags_.error(at(node), std::move(message)); }

  bool is_map(const YAML::Node& node, const std::string& what) {
    if (node.IsMap()) return true;
    error(node, what + " must be a map");
    return false;
  }

  std::optional<Written> scalar(const YAML::Node& node, const std::string& what) {
    if (!node.IsScalar()) {
      error(node, what + " must be a single value");
      return std::nullopt;
    }
    return Written{node.Scalar(), at(node)};
  }

  /// Reports every key of `map` not in `known`, and duplicates.
  void check_keys(const YAML::Node& map, const std::set<std::string>& known, const std::string& what) {
    std::set<std::string> seen;
    for (const auto& kv : map) {
      const std::string key = kv.first.Scalar();
      if (!seen.insert(key).second) {
        error(kv.first, "duplicate key '" + key + "' in " + what);
      } else if (!known.count(key)) {
        std::string list;
        for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
        error(kv.first, "unknown key '" + key + "' in " + what + " (expected one of: " + list + ")");
      }
    }
  }

  void read_input(StageSpec& stage, const YAML::Node& key, const YAML::Node& value) {
    InputSpec in;
    in.port = key.Scalar();
    in.where = at(key);
    const std::string what = "stage '" + stage.name + "' input '" + in.port + "'";
    YAML::Node from;
    from.reset(value);  // reset, not =: a yaml-cpp Node's = writes through to what it refers to
    if (value.IsMap()) {
      check_keys(value, {"from", "window", "capacity", "policy"}, what);
      from.reset(value["from"]);
      if (!from) {
        error(value, what + ": missing 'from: STAGE.PORT'");
        return;
      }
      for (auto [name, slot] : {std::pair{"window", &in.window}, std::pair{"capacity", &in.capacity},
                                std::pair{"policy", &in.policy}})
        if (value[name]) *slot = scalar(value[name], what + " " + name);
    }
    auto text = scalar(from, what);
    if (!text) return;
    in.from_where = text->where;
    auto dot = text->text.find('.');
    if (dot == std::string::npos || dot == 0 || dot + 1 == text->text.size()) {
      error(from, what + ": expected STAGE.PORT, got '" + text->text + "'");
      return;
    }
    in.from_stage = text->text.substr(0, dot);
    in.from_port = text->text.substr(dot + 1);
    stage.inputs.push_back(std::move(in));
  }

  void read_stage(GraphFile& g, const YAML::Node& key, const YAML::Node& value) {
    StageSpec s;
    s.name = key.Scalar();
    s.where = at(key);
    const std::string what = "stage '" + s.name + "'";
    if (!is_map(value, what)) return;
    check_keys(value, {"type", "params", "in"}, what);
    if (!value["type"]) {
      error(key, what + ": missing 'type'");
      return;
    }
    auto type = scalar(value["type"], what + " type");
    if (!type) return;
    s.type = *type;
    if (const auto params = value["params"]) {
      if (is_map(params, what + " params")) {
        for (const auto& kv : params) {
          auto v = scalar(kv.second, what + " parameter '" + kv.first.Scalar() + "'");
          if (!v) continue;
          s.params.emplace_back(kv.first.Scalar(), *v);
          s.param_where.push_back(at(kv.first));
        }
      }
    }
    if (const auto in = value["in"]) {
      if (is_map(in, what + " in")) {
        std::set<std::string> seen;
        for (const auto& kv : in) {
          if (!seen.insert(kv.first.Scalar()).second) {
            error(kv.first, what + ": input '" + kv.first.Scalar() + "' connected twice");
            continue;
          }
          read_input(s, kv.first, kv.second);
        }
      }
    }
    g.stages.push_back(std::move(s));
  }

  void read(const YAML::Node& root, GraphFile& g) {
    if (!root || root.IsNull()) {
      diags_.error({file_, 1, 1}, "the graph file is empty");
      return;
    }
    if (!is_map(root, "a graph file")) return;
    check_keys(root, {"graph", "pipeline", "stages", "lcm"}, "the graph file");
    if (root["graph"]) {
      if (auto name = scalar(root["graph"], "graph")) g.name = name->text;
    }
    if (const auto p = root["pipeline"]) {
      if (is_map(p, "pipeline")) {
        check_keys(p, {"depth", "workers", "mode", "on_error", "prefetch"}, "pipeline");
        for (auto [name, slot] : {std::pair{"depth", &g.pipeline.depth},
                                  std::pair{"workers", &g.pipeline.workers},
                                  std::pair{"mode", &g.pipeline.mode},
                                  std::pair{"on_error", &g.pipeline.on_error},
                                  std::pair{"prefetch", &g.pipeline.prefetch}})
          if (p[name]) *slot = scalar(p[name], std::string("pipeline ") + name);
      }
    }
    if (const auto l = root["lcm"]) {
      if (is_map(l, "lcm")) {
        check_keys(l, {"url", "stats_channel", "stats_hz"}, "lcm");
        for (auto [name, slot] : {std::pair{"url", &g.lcm.url}, std::pair{"stats_channel", &g.lcm.stats_channel},
                                  std::pair{"stats_hz", &g.lcm.stats_hz}})
          if (l[name]) *slot = scalar(l[name], std::string("lcm ") + name);
      }
    }
    const auto stages = root["stages"];
    if (!stages) {
      error(root, "the graph file has no 'stages' section");
      return;
    }
    if (!is_map(stages, "stages")) return;
    std::set<std::string> names;
    for (const auto& kv : stages) {
      const std::string name = kv.first.Scalar();
      if (!names.insert(name).second) {
        error(kv.first, "duplicate stage name '" + name + "'");
        continue;
      }
      if (name.find('.') != std::string::npos || name.empty()) {
        error(kv.first, "stage name '" + name + "' must not be empty or contain '.'");
        continue;
      }
      read_stage(g, kv.first, kv.second);
    }
  }

 private:
  std::string file_;
  Diagnostics& diags_;
};

}  // namespace

GraphFile parse_graph_text(const std::string& text, const std::string& file, Diagnostics& diags) {
  GraphFile g;
  g.file = file;
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    diags.error({file, e.mark.line + 1, e.mark.column + 1}, "YAML syntax: " + e.msg);
    return g;
  }
  Reader(file, diags).read(root, g);
  return g;
}

GraphFile read_graph_file(const std::string& path, Diagnostics& diags) {
  std::ifstream in(path);
  if (!in) {
    diags.error({path, 0, 0}, "cannot open the graph file");
    GraphFile g;
    g.file = path;
    return g;
  }
  std::stringstream text;
  text << in.rdbuf();
  return parse_graph_text(text.str(), path, diags);
}

void apply_overrides(GraphFile& g, const Overrides& o, Diagnostics& diags) {
  const auto cli = [](const std::string& arg) { return SourceLocation{"command line: " + arg, 0, 0}; };
  for (const auto& set : o.sets) {
    const std::string arg = "--set " + set;
    auto eq = set.find('=');
    auto dot = set.find('.');
    if (eq == std::string::npos || dot == std::string::npos || dot > eq || dot == 0 || dot + 1 == eq) {
      diags.error(cli(arg), "expected --set STAGE.PARAM=VALUE");
      continue;
    }
    std::string stage = set.substr(0, dot), param = set.substr(dot + 1, eq - dot - 1);
    std::string value = set.substr(eq + 1);
    StageSpec* target = nullptr;
    for (auto& s : g.stages)
      if (s.name == stage) target = &s;
    if (!target) {
      diags.error(cli(arg), "no stage '" + stage + "' in " + g.file);
      continue;
    }
    bool replaced = false;
    for (size_t i = 0; i < target->params.size(); ++i) {
      if (target->params[i].first == param) {
        target->params[i].second = {value, cli(arg)};
        target->param_where[i] = cli(arg);
        replaced = true;
      }
    }
    if (!replaced) {
      target->params.emplace_back(param, Written{value, cli(arg)});
      target->param_where.push_back(cli(arg));
    }
  }
  if (o.depth) g.pipeline.depth = Written{*o.depth, cli("--depth " + *o.depth)};
  if (o.workers) g.pipeline.workers = Written{*o.workers, cli("--workers " + *o.workers)};
  if (o.mode) g.pipeline.mode = Written{*o.mode, cli("--mode " + *o.mode)};
  if (o.lcm_url) g.lcm.url = Written{*o.lcm_url, cli("--lcm-url " + *o.lcm_url)};
}

}  // namespace graspflow
