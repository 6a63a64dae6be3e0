#include "bus/lcm_section.h"

#include "engine/registry.h"

namespace graspflow::bus {

void LcmSection::declare(SettingList<LcmSection>& s) {
  s.add(&LcmSection::url, "url", "", "the LCM URL of every LCM stage that names none (ttl=0: this machine only)");
  s.add(&LcmSection::stats_channel, "stats_channel", "",
        "publish the run's metrics on this channel (pipeline_stats_t); empty: not at all");
  s.add(&LcmSection::stats_hz, "stats_hz", "Hz", "how often the metrics are published").range(0.1, 100);
}

LcmSection LcmSection::of(const Params& stage_params) {
  const Params* section = stage_params.section("lcm");
  return section ? read_settings<LcmSection>(*section) : LcmSection{};
}

LcmSection LcmSection::of(const Graph& graph) { return read_settings<LcmSection>(graph.section("lcm")); }

std::string stage_url(const std::string& own_url, const Params& stage_params) {
  return own_url.empty() ? LcmSection::of(stage_params).url : own_url;
}

}  // namespace graspflow::bus

GRASPFLOW_REGISTER_SECTION("lcm", graspflow::bus::LcmSection, "where the graph's LCM stages talk, and the statistics channel")
