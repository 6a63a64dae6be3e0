// detect.rotated_boxes: the rigid objects of a mixed pile as rotated boxes, by source 004's
// detector (section III-B; detector/network.h) on an RGB-D image (docs/mixed-piles.md).
//
// The model file (graspflow detector train) is read once at open, and one blank frame run there
// (libtorch and oneDNN make their kernels and caches on a first call); each frame is resized to the
// network's input, run with one libtorch thread (the engine's workers own the cores: a parallel
// stage runs one frame on each), decoded by Eq. 1 to 5, thresholded by score and suppressed by
// RIoU. Each box also gets the 3-D point at its centre from the depth.
//
// Parameters:
//   model            string, the model file (default models/mixed_detector.pt)
//   score_threshold  double, objectness times the kind's probability (default 0.25)
//   nms_overlap      double, a box overlapping a better one by more than this is dropped (default 0.3)
//   nms_measure      string, riou, ariou or iou (default riou)
//   max_boxes        int, at most this many per frame (default 50)
//   debug_dir        string, the boxes drawn on the colour image, coloured by kind (as Fig. 5)
#pragma once

#include <atomic>

#include "detector/inference.h"
#include "engine/stage.h"
#include "stages/debug_images.h"
#include "stages/payload/rotated_boxes.h"

namespace graspflow::vision {

class RotatedBoxesStage : public Stage {
 public:
  struct Settings {
    std::string model = "models/mixed_detector.pt";
    double score_threshold = 0.25;
    double nms_overlap = 0.3;
    rotated_box::Measure nms_measure = rotated_box::Measure::riou;
    int64_t max_boxes = 50;
    static void declare(SettingList<Settings>& s);
  };
  static Contract contract();
  Status open(const Params& params) override;
  Status process(FrameContext& frame) override;
  std::string report() const override;

 private:
  Settings settings_;
  detector::DetectOptions options_;
  detector::RotatedYolo net_{nullptr};
  std::atomic<uint64_t> boxes_{0}, frames_{0}, empty_{0};
  DebugImages debug_;
};

}  // namespace graspflow::vision
