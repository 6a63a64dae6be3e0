// The one logging call: a line for the person running the graph, on stderr.
#pragma once

#include <cstdio>
#include <string>

namespace graspflow {

inline void log_note(const std::string& line) { std::fprintf(stderr, "graspflow: %s\n", line.c_str()); }

}  // namespace graspflow
