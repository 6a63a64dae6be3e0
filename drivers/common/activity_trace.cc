#include "drivers/common/activity_trace.h"

#include "engine/provenance.h"

namespace graspflow::drivers {

ActivityTrace::ActivityTrace(std::string process, std::string track)
    : process_(std::move(process)), track_(std::move(track)), origin_utime_(utime_now()) {}

void ActivityTrace::begin(const std::string& name, int64_t command_seq, const graspflow_msgs::header_t& header,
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

void ActivityTrace::slice(const std::string& name, int64_t begin_utime, int64_t end_utime, int64_t frame_seq) {
  TraceSlice s;
  s.name = name;
  s.ts_us = static_cast<double>(begin_utime - origin_utime_);
  s.dur_us = static_cast<double>(std::max<int64_t>(end_utime - begin_utime, 0));
  s.frame = s.source_seq = static_cast<uint64_t>(frame_seq);
  std::lock_guard lock(mutex_);
  slices_.push_back(std::move(s));
}

void ActivityTrace::end() {
  std::lock_guard lock(mutex_);
  end_locked(utime_now());
}

void ActivityTrace::end_locked(int64_t utime) {
  if (!open_) return;
  slices_.back().dur_us = static_cast<double>(std::max<int64_t>(utime - open_begin_utime_, 0));
  open_ = false;
}

bool ActivityTrace::write(const std::string& path) {
  std::lock_guard lock(mutex_);
  end_locked(utime_now());
  return write_trace_file(path, process_, origin_utime_, {track_}, slices_, 0);
}

}  // namespace graspflow::drivers
