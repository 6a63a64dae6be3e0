// grasp.outline: grasps at outline points of a garment hanging from one gripper (source 003,
// section 4.3), seen in depth.
//
// On the cloth's mask (segment.depth_cone's), per frame:
//   1. its edges and junctions in depth (stages/grasp/depth_edges.h, section 4.3.1);
//   2. the outline points (stages/grasp/outline_points.h, section 4.3.2): each junction of
//      three edges that passes the four conditions of a fold, and the near-horizontal edges;
//   3. a candidate per outline point (none within `grip_clear_px` of where the robot holds the
//      cloth, `info`'s grips: the top edge by the gripper is no outline point to unfold by):
//      for a fold, on its lowest edge e3 `fold_offset_px` from
//      the junction ("the candidates are lying at the lowest edge of the fold near the
//      junction"); for a horizontal edge, its middle. Folds first, nearest the grip first;
//      then horizontal edges, longest first (source 003 picks one of them at random: the
//      longest is the choice a procedure can repeat);
//   4. each of the first `max_candidates` checked for graspability (section 4.3.3,
//      stages/grasp/graspability.h): the fast test (a layer within 3 cm behind), then the
//      exhaustive test of the virtual gripper at 4 points along the edge, every orientation in
//      18-degree steps, ranked by Eq. 7; its best free orientation is the grasp's pose.
// Output: every candidate checked, in that order, feasible or with rejected_because saying why
// not; the first feasible one is the grasp (score = 1 - Eq. 7's cost). Nothing when the frame
// has no outline point.
//
// Parallel across frames: the engine's workers check the frames' candidates at once.
#pragma once

#include <string>
#include <vector>

#include "engine/stage.h"
#include "stages/debug_images.h"
#include "stages/grasp/depth_edges.h"
#include "stages/grasp/graspability.h"
#include "stages/grasp/outline_points.h"
#include "stages/payload/corners.h"
#include "stages/payload/depth.h"
#include "stages/payload/foreground.h"
#include "stages/payload/image.h"

namespace graspflow::vision {

/// An outline point to grasp at, before it is checked (steps 1 to 3 above).
struct OutlineCandidate {
  bool fold = false;     ///< a fold's, or else a near-horizontal edge's
  cv::Point pixel;       ///< where in the depth image
  cv::Point junction;    ///< a fold's junction (pixel)
  cv::Vec3d point;       ///< the cloth there, camera frame
  cv::Vec3d along;       ///< the edge's direction there (unit, 3-D): the 4 test points lie along it
  double length_px = 0;      ///< a horizontal edge's coarse segment's length
  double rounding_m = 0;     ///< a horizontal edge's edge_rounding_m (outline_points.h)
  const char* what() const { return fold ? "fold" : "horizontal edge"; }
};

/// What one depth image shows of the outline: its edges, the junctions judged, and the
/// candidates in the stage's order (folds, highest first; then horizontal edges, longest
/// first), none within `grip_clear_px` of a grip of `info` (when given) and no horizontal edge
/// that is a crease (find_outline, below the stage).
struct OutlineView {
  DepthEdges edges;
  std::vector<FoldVerdict> verdicts;
  std::vector<OutlineCandidate> candidates;
};

/// The cloth's points, camera frame: the depth's readings inside the mask.
std::vector<cv::Vec3f> masked_cloud(const DepthImage& depth, const cv::Mat& mask);

/// Section 4.3.3 on one candidate: the exhaustive test at 4 points 1 cm apart along its edge,
/// the best free orientation its pose (score = 1 - Eq. 7's cost), or why there is none (with the
/// fast test's verdict).
GraspCandidate check_candidate(const Graspability& graspability, const VirtualGripper& gripper,
                               const OutlineCandidate& candidate, double step_deg);

class OutlineGrasp : public Stage {
 public:
  struct Settings {
    double edge_step_m = 0.01;
    double gap_m = 0.02;
    int fold_offset_px = 5;
    bool horizontal = true;
    int max_candidates = 4;
    double grip_clear_px = 120;
    double crease_m = 0.008;
    double step_deg = 18;
    static void declare(SettingList<Settings>& s);
  };
  static Contract contract();
  Status open(const Params& params) override;
  Status process(FrameContext& frame) override;
  std::string report() const override { return debug_.report(); }

 private:
  Settings settings_;
  DebugImages debug_;
};

/// Steps 1 to 3 of the stage on one depth image, with its settings.
OutlineView find_outline(const DepthImage& depth, const cv::Mat& mask, const FrameInfo* info,
                         const OutlineGrasp::Settings& settings);

}  // namespace graspflow::vision
