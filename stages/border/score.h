// border.score: border classification by multi-view curvature (source 000, section III-B, Eq. 1,
// footnotes 3 and 7).
//
//   S_t(u) = C_t(u) * S_{t-1}(u + F_t(u)) + 1   on E'_t,   0 elsewhere
//
// E'_t is the boundary E_t dilated inward, in the foreground only, by delta; S_{t-1} is sampled
// bilinearly at the sub-pixel u + F_t(u) (footnote 3). S is (1 plus) the expected number of
// earlier frames over which a point stayed on the boundary: a real border stays, a fold rolls
// away as the towel turns. The border points B_t are the edge points of E_t whose score,
// averaged over a disk of radius delta restricted to the foreground, exceeds `threshold` for
// edges more than `steep_deg` from horizontal, and `threshold_horizontal` otherwise (footnote
// 7: horizontal folds are not stable on a hanging towel).
//
// Serial: S_t needs S_{t-1}. The first frame, and any frame whose flow is missing or leads to
// another frame than the one this stage saw last, starts again from S = 0 (Eq. 1's start).
//
// Topology:
//   border: { type: border.score, in: { foreground: segment.foreground, flow: flow.flow } }
#pragma once

#include <cstdint>
#include <optional>

#include "engine/stage.h"
#include "stages/debug_images.h"
#include "stages/payload/border.h"
#include "stages/payload/flow.h"

namespace graspflow::vision {

class BorderScore : public Stage {
 public:
  struct Settings {
    double delta_px = 40;
    double threshold = 1.7;
    double threshold_horizontal = 0;
    double steep_deg = 35;
    static void declare(SettingList<Settings>& s);
  };
  static Contract contract();
  Status open(const Params& params) override;
  Status process(FrameContext& frame) override;
  std::string report() const override { return debug_.report(); }

  /// One step of Eq. 1 and the classification; `flow` null starts again from S = 0.
  BorderMap step(const Foreground& foreground, const FlowField* flow, uint64_t seq);

 private:
  Settings settings_;
  cv::Mat previous_score_;
  std::optional<uint64_t> previous_seq_;
  DebugImages debug_;
};

}  // namespace graspflow::vision
