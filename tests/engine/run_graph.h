// Helpers that load a graph from YAML text and run it, for the engine tests.
#pragma once

#include <optional>
#include <string>

#include "engine/graph.h"
#include "engine/scheduler.h"

namespace graspflow::testing {

/// Builds a graph from text; fails the calling test with the diagnostics if it does not load.
std::optional<Graph> graph_from_text(const std::string& yaml, const Overrides& overrides = {});

/// Loads and runs; the graph must load.
RunResult run_text(const std::string& yaml, RunOptions options = {});

/// The diagnostics of loading `yaml` as "test.yaml" (empty when it loads).
Diagnostics load_errors(const std::string& yaml, const Overrides& overrides = {});

}  // namespace graspflow::testing
