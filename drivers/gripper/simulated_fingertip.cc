#include "drivers/gripper/simulated_fingertip.h"

namespace graspflow::drivers {

Result<SimulatedFingertip> SimulatedFingertip::open(const std::string& dir, int material) {
  auto all = tactile::list_biotac_recordings(dir);
  if (!all) return all.status();
  SimulatedFingertip f;
  f.material_ = material;
  for (const auto& r : *all)
    if (r.material == material) f.files_.push_back(r);
  if (f.files_.empty())
    return Status::error(dir + ": no recording of material " + std::to_string(material) + " (matM/matM_N_bio.csv)");
  return f;
}

Result<tactile::TactileWindow> SimulatedFingertip::next_rub() {
  const tactile::RecordingFile& file = files_[next_];
  next_ = (next_ + 1) % files_.size();
  return tactile::read_biotac_csv(file.path);
}

}  // namespace graspflow::drivers
