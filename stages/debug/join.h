// debug.join: joins up to eight ticks of one frame back into one, failing the frame when two
// of them belong to different frames.
//
// The stand-in for a stage that fuses branches (stereo and segmentation into corners): with
// debug.busy branches between a source and it, it makes the join-heavy graph of the engine's
// benchmark, where no link can be fused and every branch is a task of its own.
//
// Inputs: in1 (required), in2 ... in8 (optional: leave unconnected what a graph does not use).
// Output: out, in1's tick.
//
//   stages:
//     join: { type: debug.join, in: { in1: left.out, in2: right.out } }
#pragma once

#include "engine/stage.h"

namespace graspflow::debug {

class JoinStage : public Stage {
 public:
  static constexpr int kInputs = 8;
  static Contract contract();
  Status process(FrameContext& frame) override;
};

}  // namespace graspflow::debug
