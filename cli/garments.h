// Spread garments (source 003, section 4.2; docs/garments.md): the simulated data set
// (graspflow synth --scene spread_garments), learning the polygonal models from it
// (graspflow garments train) and Table 1 of source 003 on it (graspflow garments eval).
#pragma once

#include <cstdint>
#include <string>

namespace graspflow::cli {

struct GarmentSynthCommand {
  std::string out;
  int per_category = 10;
  uint64_t seed = 1;
  int width = 1280, height = 1024;
  double cm_per_px = 0.09;
  std::string format = "png";
  int jobs = 0;
};
int garment_synth(const GarmentSynthCommand& command);

struct GarmentTrainCommand {
  std::string data;
  std::string out;
  std::string pictures;  ///< a folder for one picture per model
};
int garment_train(const GarmentTrainCommand& command);

struct GarmentEvalCommand {
  std::string models = "models/garments.yaml";
  std::string data;
  std::string json;
  std::string pictures;  ///< a folder for one overlay per image
  int threads = 0;
};
int garment_eval(const GarmentEvalCommand& command);

}  // namespace graspflow::cli
