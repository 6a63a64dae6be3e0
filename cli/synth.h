// `graspflow synth` and `graspflow eval`: simulated data sets with ground truth, and the
// evaluation of source 000, section V, on them. docs/evaluation.md is the reference.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace graspflow::cli {

struct SynthCommand {
  std::string out;
  int towels = 25;
  int trials = 2;  ///< trial 0 held by a point, 1 by a corner, then alternating
  uint64_t seed = 1;
  int views = 16;
  double step_deg = 12;
  int width = 1632, height = 1224;
  std::string format = "jpg";
  int jobs = 0;  ///< 0: one per core
  bool flow_truth = false;  ///< also write flow/NNNNNN.flo, the true flow to the previous view
};
int synth(const SynthCommand& command);

struct EvalCommand {
  std::string graph;
  std::string dataset;
  std::string json;
  std::string detections;  ///< per-frame detections and truth, JSON
  std::vector<std::string> sets;  ///< STAGE.PARAM=VALUE, as run's --set
  double train_fraction = 0.2;
};
int evaluate(const EvalCommand& command);

}  // namespace graspflow::cli
