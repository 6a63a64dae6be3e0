// report.results: a declared result sink. It takes one output of the graph (any type) and,
// after the run, says what that output carried: on how many frames it carried something, and
// one line for each such frame, by the source's own number (a video's frame, a sender's header.seq; the
// engine's number where the source has none) (payload types describe themselves in stages/report/describe.h:
// corners by their tips, grasps by their 3-D position and approach).
//
// A run whose output carried nothing on every frame says so; with `require: true` it also fails
// (exit 1): a main job that finds no corner has not done its job.
//
// Topology: one report per output worth telling a person about; the stage's name says what
// the output is in the report.
//   found_corners:  { type: report.results, in: { in: corners.corners }, params: { require: true } }
//   planned_grasps: { type: report.results, in: { in: grasp.grasps } }
//
// Parameters:
//   require    bool, fail the run when no frame carried anything (default false)
//   max_lines  int, frames listed at most; the rest are counted (default 20)
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "engine/stage.h"

namespace graspflow::report {

class ResultsReport : public Stage {
 public:
  struct Settings {
    bool require = false;
    int64_t max_lines = 20;
    static void declare(SettingList<Settings>& s);
  };
  static Contract contract();
  Status open(const Params& params) override;
  Status process(FrameContext& frame) override;
  Status close() override;
  std::string report() const override;

 private:
  Settings settings_;
  uint64_t frames_ = 0;
  std::vector<std::pair<uint64_t, std::string>> found_;  // frame, description
};

}  // namespace graspflow::report
