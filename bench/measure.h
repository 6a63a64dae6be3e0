// What the benchmarks share: medians with their spread, and graphs loaded from text or file.
#pragma once

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "engine/graph.h"
#include "engine/registry.h"

namespace graspflow::bench {

struct Spread {
  double median = 0, min = 0, max = 0;
};

inline Spread spread(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return {v[v.size() / 2], v.front(), v.back()};
}

/// A graph from a file (or from text when `is_text`), with overrides; exits on an error.
inline Graph load_or_exit(const std::string& path_or_text, const Overrides& overrides, bool is_text) {
  Diagnostics d;
  GraphFile f = is_text ? parse_graph_text(path_or_text, "bench", d) : read_graph_file(path_or_text, d);
  apply_overrides(f, overrides, d);
  auto g = d.empty() ? build_graph(f, StageRegistry::global(), d) : std::nullopt;
  if (!g) {
    std::fprintf(stderr, "%s", d.str().c_str());
    std::exit(1);
  }
  return *g;
}

}  // namespace graspflow::bench
