// The simulated gripper's tactile fingertip: a rub replays a real BioTac recording of the
// material the fingers are said to hold (--tactile-material), the next one of that material at
// each rub, so that a graph classifying fabrics sees on LCM what a live sensor would send.
#pragma once

#include <string>
#include <vector>

#include "engine/diagnostics.h"
#include "tactile/biotac_csv.h"

namespace graspflow::drivers {

class SimulatedFingertip {
 public:
  /// The recordings of `material` under `dir`; an error when there are none.
  static Result<SimulatedFingertip> open(const std::string& dir, int material);
  /// The next rub's readings (cycling through the recordings), or why the file cannot be read.
  Result<tactile::TactileWindow> next_rub();
  int material() const { return material_; }
  size_t recordings() const { return files_.size(); }

 private:
  std::vector<tactile::RecordingFile> files_;
  size_t next_ = 0;
  int material_ = 0;
};

}  // namespace graspflow::drivers
