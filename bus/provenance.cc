#include "bus/provenance.h"

#include "bus/limits.h"

namespace graspflow::bus {

graspflow_msgs::provenance_t to_message(const Provenance& p) {
  graspflow_msgs::provenance_t m;
  m.capture_utime = p.capture_utime;
  m.origin = p.origin;
  // The oldest calls give way when a frame has been through more than a message holds.
  const size_t skip = p.stages.size() > kMaxProvenanceStages ? p.stages.size() - kMaxProvenanceStages : 0;
  for (size_t i = skip; i < p.stages.size(); ++i) {
    const StageCall& c = p.stages[i];
    graspflow_msgs::stage_time_t t;
    t.process = c.process;
    t.stage = c.stage;
    t.start_utime = c.start_utime;
    t.end_utime = c.end_utime;
    m.stages.push_back(std::move(t));
  }
  m.num_stages = static_cast<int32_t>(m.stages.size());
  return m;
}

Provenance arrived_with(const graspflow_msgs::header_t& header) {
  const graspflow_msgs::provenance_t& m = header.provenance;
  Provenance p;
  if (m.capture_utime == 0) return p;
  p.capture_utime = m.capture_utime;
  p.origin = m.origin;
  for (const auto& t : m.stages) p.stages.push_back({t.process, t.stage, t.start_utime, t.end_utime});
  p.sent_utime = header.utime;
  return p;
}

}  // namespace graspflow::bus
