// The truth a hanging garment's grasp points are judged by (source 003, section 4.3.5), from
// the simulated cloth itself, never from what the perception believes:
//   - on_real_outline: is the cloth seen at a suggested grasp point the garment's real outline
//     (within `hem_within_m` of a hem, measured along the cloth), or a crease of it;
//   - layers_grasped: how many separate pieces of cloth a planned grasp would close on, from the
//     cloth mesh inside the virtual gripper's fingers: an unfolding grasp is to take one layer.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "sim/towel.h"
#include "stages/grasp/graspability.h"

namespace graspflow::eval {

struct OutlineTruthRule {
  double hem_within_m = 0.02;  ///< the fingers' grasp area is 1.5 cm deep: a hem this near is taken
  int radius_px = 3;           ///< a depth edge's pixel and the render's differ by a pixel or two
  double near_layer_m = 0.01;  ///< the cloth within this of the nearest seen around the point is its front layer
};

/// Whether the front layer of cloth around `pixel` (the towel pixels within radius_px whose true
/// depth is within near_layer_m of the nearest) reaches within hem_within_m of a hem. `hem_m`
/// and `depth` are a view's truth maps (sim::ViewTruth: metres along the cloth to the nearest
/// hem, -1 off the towel; true depth). False where no towel is seen there.
bool on_real_outline(cv::Point2f pixel, const cv::Mat& hem_m, const cv::Mat& depth, const OutlineTruthRule& rule = {});

struct LayerRule {
  double sample_m = 0.004;  ///< the mesh's triangles are sampled this finely
  double link_m = 0.01;     ///< samples this near on the flat cloth are one piece
};

/// The pieces of cloth between the fingers of `gripper` placed at `point` (its grasp area's
/// centre) turned by `rotation` (columns: approach, closing, across; camera frame): the mesh's
/// surface samples there, grouped by nearness on the flat cloth (towel coordinates). 0: the
/// grasp closes on nothing; 1: on one layer; 2 or more: on that many layers. A grasp right across
/// a crease takes one connected piece and counts as one.
int layers_grasped(const sim::ClothMesh& mesh, const vision::VirtualGripper& gripper, cv::Vec3d point,
                   const cv::Matx33d& rotation, const LayerRule& rule = {});

}  // namespace graspflow::eval
