// `graspflow tactile train` and `graspflow tactile eval`: the fabric classifier of source 003
// section 2.2.2 on BioTac recordings. docs/tactile.md is the reference.
#pragma once

#include <cstdint>
#include <string>

namespace graspflow::cli {

struct TactileTrainCommand {
  std::string data;
  std::string out;
  uint64_t seed = 1;
  double train_fraction = 0.6;
  int per_material = 0;  ///< 0: the whole training share
  double first_s = 0;    ///< > 0: only the first seconds of each steady slide
  int threads = 0;       ///< 0: one per core
};
int tactile_train(const TactileTrainCommand& command);

struct TactileEvalCommand {
  std::string model;
  std::string data;
  std::string json;
  std::string confusion_png;
  int threads = 0;
};
int tactile_eval(const TactileEvalCommand& command);

}  // namespace graspflow::cli
