// Hanging garments (source 003, sections 3.3 and 4.3; docs/hanging.md): the evaluation of the
// outline-point grasps on towels simulated hanging from one gripper, judged by the cloth's truth
// (graspflow hanging eval); and the lowest-point regrasp in the simulated cell (graspflow hanging
// trial).
#pragma once

#include <cstdint>
#include <string>

#include "unfold/lowest_point_trial.h"

namespace graspflow::cli {

struct HangingEvalCommand {
  int trials = 20;
  uint64_t seed = 1;
  int views = 90;           ///< per full turn (source 003: 80 to 90)
  double turn_s = 27;       ///< a full turn, turning steadily (source 003: 25.4 s to detect folds over a full turn)
  int width = 816, height = 612;
  int decide_after = 6;     ///< source 003: a fold seen in more than 6 images ends the rotation
  int at_least = 3;         ///< and after a full turn, the most-seen fold if in more than 3
  double match_m = 0.03;    ///< a fold this near one seen before (the garment's frame) is that one
  double crease_m = 0.008;  ///< grasp.outline's crease_m; 0 keeps every horizontal edge
  bool single_view = false;  ///< the collision test on the view's own points, not the turn's merged model
  int max_checks = 6;       ///< graspability checks per trial at most (about 0.2 s each)
  int threads = 0;
  std::string json;
  std::string pictures;
};
int hanging_eval(const HangingEvalCommand& command);

/// `graspflow hanging trial`: one lowest-point trial against a running cell (tools/run-cell
/// --scene hanging); prints what the world's truth says of it and its steps (also to `report`
/// if given). 0: held by its lowest point; 1: not; 2: a setup error.
int hanging_trial(unfold::LowestPointOptions options, const std::string& report);

}  // namespace graspflow::cli
