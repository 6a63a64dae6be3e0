// `graspflow trace FILE... --out MERGED`: the --trace files of several processes (graphs run
// by `graspflow run --trace`, the drivers' `--trace`) on one clock, as one Perfetto timeline,
// with each frame's hops between processes drawn as arrows and measured. docs/cli.md is the
// reference; docs/architecture.md, "Provenance", says what one clock assumes.
#pragma once

#include <string>
#include <vector>

namespace graspflow::cli {

struct TraceCommand {
  std::vector<std::string> inputs;
  std::string out;
};
int trace(const TraceCommand& command);

}  // namespace graspflow::cli
