#include "drivers/common/command_trace.h"

#include "engine/provenance.h"

namespace graspflow::drivers {

CommandTrace::CommandTrace(std::string process) : process_(std::move(process)), origin_utime_(utime_now()) {}

void CommandTrace::begin(const std::string& name, int64_t command_seq, const graspflow_msgs::header_t& header,
                         int64_t received_utime) {
  const int64_t accepted = utime_now();
  std::lock_guard lock(mutex_);
  end_locked(received_utime);
  TraceSlice check;
  check.name = "check";
  check.ts_us = static_cast<double>(received_utime - origin_utime_);
  check.dur_us = static_cast<double>(std::max<int64_t>(accepted - received_utime, 0));
  check.frame = static_cast<uint64_t>(command_seq);
  check.source_seq = static_cast<uint64_t>(header.seq);
  // The process that sent it: the last in its provenance, else its header's sender.
  check.from = header.provenance.stages.empty() ? header.sender : header.provenance.stages.back().process;
  check.sent_utime = header.utime;
  TraceSlice motion = check;
  motion.name = name;
  motion.ts_us = static_cast<double>(accepted - origin_utime_);
  motion.dur_us = 0;
  motion.from.clear();  // the check says where it came from
  motion.sent_utime = 0;
  slices_.push_back(std::move(check));
  slices_.push_back(std::move(motion));
  open_ = true;
  open_begin_utime_ = accepted;
}

void CommandTrace::end() {
  std::lock_guard lock(mutex_);
  end_locked(utime_now());
}

void CommandTrace::end_locked(int64_t utime) {
  if (!open_) return;
  slices_.back().dur_us = static_cast<double>(std::max<int64_t>(utime - open_begin_utime_, 0));
  open_ = false;
}

bool CommandTrace::write(const std::string& path) {
  std::lock_guard lock(mutex_);
  end_locked(utime_now());
  return write_trace_file(path, process_, origin_utime_, {"commands"}, slices_, 0);
}

}  // namespace graspflow::drivers
