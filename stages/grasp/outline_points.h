// Outline points of a hanging garment (source 003, section 4.3.2), from the edges and junctions
// in depth (stages/grasp/depth_edges.h): folds and near-horizontal edges, as a library
// grasp.outline (stages/grasp/outline.h) calls; docs/hanging.md.
//
// A junction is a fold when all four conditions of the text hold:
//   1. three edges meet there, e1, e2 and e3;
//   2. at least one heads up (towards the grip; `up`, the robot's vertical in the image) and
//      one of the others down: e1 is the upward one nearest the vertical, e3 the downward one
//      nearest it, e2 the third;
//   3. all three lie in one semi-plane S1 of the line of e1 (e2 and e3 on the same side of it,
//      e3 possibly along the line itself);
//   4. three layers at different depths in the `window_px` (20 x 20 px) around the junction,
//      the area cut by the edges into parts whose three largest are the layers: the one in S2
//      (the other side of e1) the farthest (L1), S1's lower one the middle (L2), S1's upper one
//      the closest (L3), each at least `layer_step_m` from the next.
// The edges' directions are those of their coarse segments (DepthEdge::heading), as the text
// says they are estimated; the layers' depths are the parts' mean depths.
//
// A near-horizontal edge is a coarse segment within `horizontal_deg` of the horizontal and at
// least `min_horizontal_px` long.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "stages/grasp/depth_edges.h"
#include "stages/payload/depth.h"

namespace graspflow::vision {

struct OutlineSettings {
  cv::Point2f up{0, -1};        ///< the robot's vertical in the image, pointing up
  double heading_deg = 30;      ///< an edge heads up (down) when it leaves the junction at least this above (below) the horizontal
  int window_px = 20;           ///< the area around a junction its layers are read in
  double layer_step_m = 0.004;  ///< layers at least this far apart in depth
  double horizontal_deg = 20;   ///< a near-horizontal edge is within this of the horizontal
  int min_horizontal_px = 15;
};

/// A junction of three edges judged by the four conditions.
struct FoldVerdict {
  int junction = -1;
  int e1 = -1, e2 = -1, e3 = -1;  ///< edges (DepthEdges::edges) as the text names them; -1 when not told
  double far_m = 0, middle_m = 0, near_m = 0;  ///< L1, L2 and L3's mean depths, when read
  std::string rejected_because;  ///< empty: a fold
  bool is_fold() const { return rejected_because.empty(); }
};

/// Every junction of three edges, judged (condition 1 passes over the others).
std::vector<FoldVerdict> judge_folds(const DepthImage& depth, const DepthEdges& edges,
                                     const OutlineSettings& settings = {});

struct HorizontalEdge {
  int edge = -1;
  cv::Point a, b;  ///< the coarse segment's ends
};

std::vector<HorizontalEdge> horizontal_edges(const DepthEdges& edges, const OutlineSettings& settings = {});

/// How the front layer's depth changes towards the edge a-b: along the edge's middle 60 %, the
/// mean depth 2 to 4 px from it minus the mean 10 to 14 px from it, on the side nearer the
/// camera; the median of those, metres (NaN where too few readings). A crease (the cloth bending
/// back behind itself) recedes towards its edge; a hem lies flat to its end.
double edge_rounding_m(const DepthImage& depth, cv::Point a, cv::Point b);

}  // namespace graspflow::vision
