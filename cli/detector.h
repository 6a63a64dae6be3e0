// graspflow detector train / eval (docs/mixed-piles.md): source 004's rotated-box detector
// trained on a mixed-pile data set with one of Table 1's losses, and Table 1 reproduced.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace graspflow::cli {

struct DetectorTrainCommand {
  std::string data, out;
  std::string loss = "griou";
  std::string measure = "riou";  ///< mse only: ariou or riou
  int epochs = 30, batch = 8, limit = 0, threads = 0, stop_after = 0;
  double learning_rate = 1e-3;
  uint64_t seed = 1;
  bool resume = false, eq5_angles = false;
};
int detector_train(const DetectorTrainCommand& command);

struct DetectorEvalCommand {
  std::string data;
  std::vector<std::string> models;
  std::string split = "test";
  std::string json;
  std::string pictures;
  double score_threshold = 0.05;  ///< low: AP integrates the whole precision-recall curve
  int limit = 0;
};
int detector_eval(const DetectorEvalCommand& command);

}  // namespace graspflow::cli
