#include "tests/engine/run_graph.h"

#include <gtest/gtest.h>

#include "engine/registry.h"

namespace graspflow::testing {

Diagnostics load_errors(const std::string& yaml, const Overrides& overrides) {
  Diagnostics diags;
  GraphFile file = parse_graph_text(yaml, "test.yaml", diags);
  if (!diags.empty()) return diags;
  apply_overrides(file, overrides, diags);
  build_graph(file, StageRegistry::global(), diags);
  return diags;
}

std::optional<Graph> graph_from_text(const std::string& yaml, const Overrides& overrides) {
  Diagnostics diags;
  GraphFile file = parse_graph_text(yaml, "test.yaml", diags);
  apply_overrides(file, overrides, diags);
  auto graph = diags.empty() ? build_graph(file, StageRegistry::global(), diags) : std::nullopt;
  EXPECT_TRUE(diags.empty()) << diags.str();
  return graph;
}

RunResult run_text(const std::string& yaml, RunOptions options) {
  auto graph = graph_from_text(yaml);
  if (!graph) {
    ADD_FAILURE() << "graph did not load";
    return {};
  }
  Scheduler scheduler(*graph, std::move(options));
  return scheduler.run();
}

}  // namespace graspflow::testing
