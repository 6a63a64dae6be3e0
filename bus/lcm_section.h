// The graph file's `lcm:` section: where the graph's LCM stages talk, and the statistics
// channel (docs/lcm.md). The bus registers it with the engine, which checks it like any other
// settings and knows nothing of what it means.
//
//   lcm: { url: "udpm://239.255.76.67:7667?ttl=0", stats_channel: GRASPFLOW_STATS, stats_hz: 2 }
#pragma once

#include <string>

#include "bus/bus.h"
#include "engine/graph.h"
#include "engine/settings.h"

namespace graspflow::bus {

struct LcmSection {
  std::string url = kDefaultUrl;
  std::string stats_channel;  ///< empty: no statistics published
  double stats_hz = 2;
  static void declare(SettingList<LcmSection>& s);

  /// The section of the graph a stage belongs to (its defaults outside a graph).
  static LcmSection of(const Params& stage_params);
  static LcmSection of(const Graph& graph);
};

/// The URL an LCM stage talks on: its own `url` parameter when set, else the graph's lcm.url.
std::string stage_url(const std::string& own_url, const Params& stage_params);

}  // namespace graspflow::bus
