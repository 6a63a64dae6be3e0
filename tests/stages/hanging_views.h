// Views of a towel simulated hanging from one gripper at a point inside it (so that it hangs in
// folds), seen by the Kinect-like depth camera, each with segment.depth_cone's mask: what the
// tests of the depth stages for hanging garments run on.
#pragma once

#include <vector>

#include <gtest/gtest.h>

#include "stages/capture/synthetic_towel.h"
#include "stages/segment/depth_cone.h"

namespace graspflow::vision::testing {

struct HangingView {
  uint64_t seq = 0;
  Packet depth;  ///< DepthImage
  Packet info;   ///< FrameInfo: where the gripper holds it
  Packet truth;  ///< TowelTruth
  Packet cloth;  ///< Foreground: segment.depth_cone's mask
};

/// `views` views `step_deg` apart at `width` x `height` (`focal_px` 0: the source's default).
inline std::vector<HangingView> hanging_views(int views, double step_deg, int width, int height, double focal_px = 0) {
  std::vector<HangingView> out;
  SyntheticTowelSource source;
  const Contract contract = SyntheticTowelSource::contract();
  Params p = Params::defaults(contract.params);
  p.set("views", int64_t{views});
  p.set("step_deg", step_deg);
  p.set("width", int64_t{width});
  p.set("height", int64_t{height});
  if (focal_px > 0) p.set("focal_px", focal_px);
  p.set("depth_camera", true);
  p.set("grip", std::string("point"));
  p.set("grip_u_m", 0.12);
  p.set("grip_v_m", 0.05);
  EXPECT_TRUE(source.open(p).is_ok());
  DepthConeSegment cone;
  const Contract cone_contract = DepthConeSegment::contract();
  EXPECT_TRUE(cone.open(Params::defaults(cone_contract.params)).is_ok());
  for (uint64_t seq = 0;; ++seq) {
    FrameContext view(contract, seq, Clock::now(), {}, nullptr);
    EXPECT_TRUE(source.process(view).is_ok());
    if (view.at_end_of_stream()) break;
    HangingView v;
    v.seq = seq;
    v.depth = view.outputs()[contract.output_index("depth")];
    v.info = view.outputs()[contract.output_index("info")];
    v.truth = view.outputs()[contract.output_index("truth")];
    FrameContext segment(cone_contract, seq, Clock::now(), {{v.depth}, {}, {v.info}}, nullptr);
    EXPECT_TRUE(cone.process(segment).is_ok());
    v.cloth = segment.outputs()[0];
    EXPECT_FALSE(v.cloth.empty()) << "view " << seq;
    out.push_back(std::move(v));
  }
  return out;
}

}  // namespace graspflow::vision::testing
