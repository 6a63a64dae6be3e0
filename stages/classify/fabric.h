// classify.fabric: the fabric under a tactile window, by a model from `graspflow tactile train`
// (source 003, section 2.2.2; docs/tactile.md). The window's steady slide is found as the model
// was trained (its data generation settings travel in the model file), its features computed
// and every pair's SVM votes. A window without a steady slide is not guessed at: its verdict
// says "not classified" and why, and the stage counts it.
//
// Parameters: model (required).
#pragma once

#include <atomic>
#include <string>

#include "engine/stage.h"
#include "tactile/training.h"

namespace graspflow::vision {

class FabricClassify : public Stage {
 public:
  struct Settings {
    std::string model = "";
    static void declare(SettingList<Settings>& s);
  };
  static Contract contract();
  Status open(const Params& params) override;
  Status process(FrameContext& frame) override;
  Status close() override;

 private:
  Settings settings_;
  tactile::Model model_;
  std::atomic<int64_t> unclassified_{0}, classified_{0};
};

}  // namespace graspflow::vision
