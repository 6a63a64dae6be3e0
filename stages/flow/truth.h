// flow.truth: the true optical flow of a simulated data set, read from the files that
// `graspflow synth --flow-truth` writes (DIR/SEQ/flow/NNNNNN.flo beside DIR/SEQ/left/NNNNNN.jpg),
// in place of an estimate. With it, the evaluation separates what border classification
// (source 000, section III-B) loses to the flow from what it loses to its cue: every point
// tracked exactly, with confidence 1 where the cloth point was seen in the previous view and 0
// where it was not (NaN flow in the file).
//
// Ports: those of flow.dis less the optional foreground, so a graph swaps the type only:
//
//   flow: { type: flow.truth, in: { image: { from: capture.left, window: 2 } } }
//
// The images must come from files (capture.stereo_dir); a missing or unreadable flow file, or
// one of another size than the image, fails the frame naming the file.
#pragma once

#include <filesystem>

#include "engine/stage.h"

namespace graspflow::vision {

/// Where a data set keeps the true flow of the view whose left image is `left_image`:
/// SEQ/left/NNNNNN.jpg -> SEQ/flow/NNNNNN.flo. synth writes there, and this stage and eval read.
std::filesystem::path true_flow_path(const std::filesystem::path& left_image);

class TrueFlow : public Stage {
 public:
  static Contract contract();
  Status process(FrameContext& frame) override;
};

}  // namespace graspflow::vision
