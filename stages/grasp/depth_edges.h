// Edges and junctions of a hanging garment in depth (source 003, section 4.3.1), the first
// step towards its outline points (section 4.3.2: folds and near-horizontal edges), as a
// library grasp.outline (stages/grasp/outline.h) calls; docs/hanging.md.
//
// The steps, as the text gives them:
//   1. Canny on the depth image: the garment's depth (inside its mask; outside it, and where
//      the sensor gave nothing, the far background) scaled to 8 bits, `depth_step_m` a grey
//      level, so that Canny's two thresholds are depth jumps: `edge_step_m` (1 cm) starts an
//      edge, `continue_step_m` (5 mm) carries one on.
//   2. The edge map thinned to one pixel (OpenCV's ximgproc thinning) and walked into chains
//      between ends and branch pixels, so that a place where edges meet is a pixel where three
//      or more chains start.
//   3. Each chain simplified twice (Douglas-Peucker): coarse (`coarse_px`), whose vertices are
//      the inflection points and whose segments give an edge's direction, then fine
//      (`fine_px`) within each coarse segment, which follows a curved edge closely enough for
//      junctions to be placed where the edges really meet.
//   4. Junctions: where two or more chains meet (branch pixels within `junction_px` of each
//      other are one junction), and, since Canny leaves gaps, where an open end of an edge has
//      another edge within `gap_m` (2 cm) of it: the junction is placed on that edge, which is
//      split there, and marked `closed_gap`. Where the edge found is one that ends there and
//      runs on in the same direction, the two are one edge broken, not a junction.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "stages/payload/depth.h"

namespace graspflow::vision {

struct DepthEdgeSettings {
  double depth_step_m = 0.002;    ///< one grey level of the depth image Canny sees (255 of them: 51 cm)
  double edge_step_m = 0.01;      ///< a jump in depth that starts an edge (Canny's high threshold)
  double continue_step_m = 0.005; ///< one that carries an edge on (its low threshold)
  int min_edge_px = 8;          ///< an edge shorter than this neither looks across a gap nor is found there (a speck of noise)
  double coarse_px = 6;         ///< the first simplification's tolerance
  double fine_px = 1.5;         ///< the second's, within each coarse segment
  double junction_px = 3;       ///< branch pixels this close are one junction
  double gap_m = 0.02;          ///< an open end looks this far for another edge (source 003: 2 cm)
};

/// One edge: a chain of edge pixels from one end or junction to the next.
struct DepthEdge {
  std::vector<cv::Point> pixels;  ///< the chain, in order
  std::vector<cv::Point> fine;    ///< its detailed representation (step 3), the chain's first and last pixels included
  std::vector<cv::Point> coarse;  ///< its coarse segments' vertices
  /// The unit direction of the coarse segment that leaves `end` (0: the first pixel, 1: the
  /// last), pointing away from it: where an edge heads from a junction.
  cv::Point2f heading(int end) const;
};

struct DepthJunction {
  cv::Point2f at;
  std::vector<int> edges;  ///< the edges that meet there
  std::vector<int> ends;   ///< for each, which of its ends is here (0 first pixel, 1 last)
  bool closed_gap = false; ///< found by looking from an open end across a gap
};

struct DepthEdges {
  cv::Mat edge_map;  ///< CV_8U, 255 on Canny's edges, before thinning
  std::vector<DepthEdge> edges;
  std::vector<DepthJunction> junctions;
};

/// The edges and junctions of the garment in `mask` (CV_8U, nonzero on the garment; empty:
/// the whole image).
DepthEdges find_depth_edges(const DepthImage& depth, const cv::Mat& mask, const DepthEdgeSettings& settings = {});

}  // namespace graspflow::vision
