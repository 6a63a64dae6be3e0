// describe(): one line of text for a payload, for report.results. Each payload type that a
// person would want to read about has its describer here; any other type is only counted.
#pragma once

#include <optional>
#include <string>

#include "engine/packet.h"

namespace graspflow::report {

/// A line about the packet's payload ("1 corner: tip (812, 430) px, 520 px"), or nullopt for
/// a type without a describer.
std::optional<std::string> describe(const Packet& packet);

}  // namespace graspflow::report
