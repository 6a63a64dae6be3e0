#include "engine/diagnostics.h"

namespace graspflow {

std::string SourceLocation::str() const {
  if (line <= 0) return file;
  return file + ":" + std::to_string(line) + ":" + std::to_string(column);
}

std::string Diagnostics::str() const {
  std::string out;
  for (const auto& d : list_) out += d.str() + "\n";
  return out;
}

}  // namespace graspflow
