// ActivityTrace: the trace of a process that runs no graph (--trace FILE), in the format of
// graspflow's (engine/trace.h), so that `graspflow trace` lays it beside the graphs' on one
// clock. A driver's: per accepted command a slice `check`, from when its message arrived until the guard accepted it
// (signature, freshness, limits), then one named for its phase and action until the motion it
// asked for ended (the arm at its goal or held, the jaws still, a rub's readings out) or the
// next command took over. Each slice carries the command's number (`frame`) and the number of the frame
// whose grasp it carries out (`source_seq`, its header.seq), which is how a frame is followed
// from the camera to the arm. graspflow-world's: a slice per picture it renders, numbered by
// the picture's frame, where that frame begins.
#pragma once

#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

#include "engine/trace.h"
#include "graspflow_msgs/header_t.hpp"

namespace graspflow::drivers {

class ActivityTrace {
 public:
  /// `process`: the driver's name; `track`: what its slices are; time 0 is now.
  explicit ActivityTrace(std::string process, std::string track = "commands");

  /// A command that arrived at `received_utime` was accepted now; ends the slice of the one
  /// before if it is still open.
  /// `header`: the command's, which says the frame, who sent it and when.
  void begin(const std::string& name, int64_t command_seq, const graspflow_msgs::header_t& header,
             int64_t received_utime);
  /// What the open command asked for is done; nothing when no slice is open.
  void end();
  /// A slice of its own, for work that no message asked for by frame (a picture rendered).
  void slice(const std::string& name, int64_t begin_utime, int64_t end_utime, int64_t frame_seq);
  /// Ends the open slice, writes the file; false when it cannot be written.
  bool write(const std::string& path);

 private:
  void end_locked(int64_t utime);

  std::string process_;
  std::string track_;
  int64_t origin_utime_;
  std::mutex mutex_;
  std::vector<TraceSlice> slices_;
  bool open_ = false;
  int64_t open_begin_utime_ = 0;
};

}  // namespace graspflow::drivers
