#include "engine/graph_file.h"

#include <filesystem>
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

  /// Every `key: scalar` of `map` (a section, a stage's params, an edge's queue), in order;
  /// `skip` is read by the caller. Which keys are known is checked against the declared
  /// settings in graph.h, so that a key is spelt out in one place only.
  WrittenSettings settings(const YAML::Node& map, const std::string& what, const char* skip = nullptr) {
    WrittenSettings out;
    std::set<std::string> seen;
    for (const auto& kv : map) {
      const std::string key = kv.first.Scalar();
      if (skip && key == skip) continue;
      if (!seen.insert(key).second) {
        error(kv.first, "duplicate key '" + key + "' in " + what);
        continue;
      }
      auto v = scalar(kv.second, what + " '" + key + "'");
      if (v) out.push_back({key, at(kv.first), *v});
    }
    return out;
  }

  void read_input(StageSpec& stage, const YAML::Node& key, const YAML::Node& value) {
    InputSpec in;
    in.port = key.Scalar();
    in.where = at(key);
    const std::string what = "stage '" + stage.name + "' input '" + in.port + "'";
    YAML::Node from;
    from.reset(value);  // reset, not =: a yaml-cpp Node's = writes through to what it refers to
    if (value.IsMap()) {
      from.reset(value["from"]);
      if (!from) {
        error(value, what + ": missing 'from: STAGE.PORT'");
        return;
      }
      in.queue = settings(value, what, "from");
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
    check_keys(value, {"type", "params", "in", "process"}, what);
    if (!value["type"]) {
      error(key, what + ": missing 'type'");
      return;
    }
    auto type = scalar(value["type"], what + " type");
    if (!type) return;
    s.type = *type;
    if (const auto process = value["process"]) {
      if (auto p = scalar(process, what + " process")) s.process = *p;
    }
    if (const auto params = value["params"]) {
      if (is_map(params, what + " params")) s.params = settings(params, what + " parameter");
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
    // Every top-level key but `graph` and `stages` is a section; graph.h says which exist.
    std::set<std::string> seen;
    for (const auto& kv : root) {
      const std::string key = kv.first.Scalar();
      if (!seen.insert(key).second) {
        error(kv.first, "duplicate key '" + key + "' in the graph file");
      } else if (key != "graph" && key != "stages" && is_map(kv.second, key)) {
        g.sections.push_back({key, at(kv.first), settings(kv.second, key)});
      }
    }
    if (root["graph"]) {
      if (auto name = scalar(root["graph"], "graph")) g.name = name->text;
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
  GraphFile failed;
  failed.file = path;
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    diags.error({path, 0, 0}, "is a folder, not a graph file");
    return failed;
  }
  std::ifstream in(path);
  if (!in) {
    diags.error({path, 0, 0}, "cannot open the graph file");
    return failed;
  }
  std::stringstream text;
  text << in.rdbuf();
  return parse_graph_text(text.str(), path, diags);
}

void StageSpec::set_param(const std::string& name, Written value) {
  for (auto& p : params)
    if (p.name == name) {
      p.name_where = value.where;
      p.value = std::move(value);
      return;
    }
  params.push_back({name, value.where, std::move(value)});
}

SectionSpec& GraphFile::section(const std::string& name, const SourceLocation& where) {
  for (auto& s : sections)
    if (s.name == name) return s;
  sections.push_back({name, where, {}});
  return sections.back();
}

namespace {

void set_in_section(SectionSpec& section, const std::string& key, Written value) {
  for (auto& s : section.settings)
    if (s.name == key) {
      s.name_where = value.where;
      s.value = std::move(value);
      return;
    }
  section.settings.push_back({key, value.where, std::move(value)});
}

}  // namespace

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
    std::string target = set.substr(0, dot), key = set.substr(dot + 1, eq - dot - 1);
    Written value{set.substr(eq + 1), cli(arg)};
    StageSpec* stage = nullptr;
    for (auto& s : g.stages)
      if (s.name == target) stage = &s;
    // No stage of that name: a section's key (graph.h reports a section nobody registered).
    if (stage)
      stage->set_param(key, std::move(value));
    else
      set_in_section(g.section(target, cli(arg)), key, std::move(value));
  }
  for (const auto& s : o.section_sets) set_in_section(g.section(s.section, cli(s.flag)), s.key, {s.value, cli(s.flag)});
}

}  // namespace graspflow
