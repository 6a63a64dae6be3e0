// Folded models (source 003, section 4.2.4, Fig. 16): after a fold, the next image is matched to
// a model of the folded garment, made from the model matched before and the fold planned.
//
// The s-th fold takes the part of the outline from F_s clockwise to T_s over the line F_s T_s.
// Every vertex between F_s and T_s, or within `near` of either, is removed, and F_s and T_s are
// added, joined by an edge. The new model's means are the angles and relative lengths of that
// polygon as observed (the vertices where the matching found them, the fold where it was
// planned); its variances are the smallest the learned model had (angles and lengths each), all
// further manipulation being of that one garment, and twice that at the new vertices and the
// edges that touch them, for the fold's own uncertainty.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "garment/model.h"

namespace graspflow::garment {

struct Fold {
  cv::Point2d from, to;  ///< F_s and T_s, on the outline; the part from F_s clockwise to T_s is folded
};

struct FoldedModel {
  GarmentModel model;
  std::vector<cv::Point2d> vertices;  ///< where the folded polygon's vertices are expected, clockwise
};

/// The model after `fold`, from `model`, the positions where its vertices were matched
/// (`observed`, one per vertex, clockwise) and the number of the fold (the new vertices are
/// named fold<number>_from and fold<number>_to). An error when the fold would leave fewer than
/// three vertices, or F_s and T_s are not distinct.
Result<FoldedModel> folded_model(const GarmentModel& model, const std::vector<cv::Point2d>& observed, const Fold& fold,
                                 double near, int number = 1);

}  // namespace graspflow::garment
