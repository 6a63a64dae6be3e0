#include "fold/messages.h"

namespace graspflow::fold {

graspflow_msgs::procedure_state_t to_message(const Procedure& p, int64_t trial, const graspflow_msgs::header_t& header) {
  graspflow_msgs::procedure_state_t m;
  m.header = header;
  m.procedure = "towel_folding";
  m.trial = trial;
  m.state = std::string(name(p.state()));
  m.attempt = p.attempt();
  m.transitions = static_cast<int64_t>(p.log().size());
  m.recovery = false;
  if (!p.log().empty()) {
    const Step& last = p.log().back();
    m.previous_state = std::string(name(last.from));
    m.event = std::string(name(last.event));
    m.reason = last.reason.size() > 512 ? last.reason.substr(0, 509) + "..." : last.reason;
    m.recovery = last.recovery;
  }
  return m;
}

}  // namespace graspflow::fold
