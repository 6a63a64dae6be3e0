#include "stages/report/results.h"

#include "engine/registry.h"
#include "stages/report/describe.h"

namespace graspflow::report {

Contract ResultsReport::contract() {
  Contract c("report.results", "After the run, says what one output of the graph carried, frame by frame");
  c.optional_input_any("in", "the output to report on");
  c.settings<Settings>();
  c.serial();
  return c;
}

void ResultsReport::Settings::declare(SettingList<Settings>& s) {
  s.add(&Settings::require, "require", "", "fail the run when no frame carried anything");
  s.add(&Settings::max_lines, "max_lines", "frames", "frames listed at most; the rest are counted").range(0, 100000);
}

Status ResultsReport::open(const Params& p) {
  settings_ = read_settings<Settings>(p);
  return Status::ok();
}

Status ResultsReport::process(FrameContext& frame) {
  ++frames_;
  if (const Packet* packet = frame.packet_optional("in"))
    found_.emplace_back(frame.source_seq(), describe(*packet).value_or("(a payload this report cannot describe)"));
  return Status::ok();
}

Status ResultsReport::close() {
  if (settings_.require && found_.empty())
    return Status::error("no frame of " + std::to_string(frames_) + " carried anything (require: true)");
  return Status::ok();
}

std::string ResultsReport::report() const {
  if (found_.empty()) return "nothing, in any of " + std::to_string(frames_) + " frames";
  std::string out = "on " + std::to_string(found_.size()) + " of " + std::to_string(frames_) + " frames";
  const size_t listed = std::min(found_.size(), static_cast<size_t>(settings_.max_lines));
  for (size_t i = 0; i < listed; ++i) out += "\nframe " + std::to_string(found_[i].first) + ": " + found_[i].second;
  if (listed < found_.size()) out += "\n... and " + std::to_string(found_.size() - listed) + " more frames";
  return out;
}

}  // namespace graspflow::report

GRASPFLOW_REGISTER_STAGE(graspflow::report::ResultsReport)
