// Rotated boxes drawn on an image, as source 004's Fig. 5 shows them: the outline, a tick from the
// centre along the long side (the angle), and for a detection its kind and score in the kind's
// colour. Used by detect.rotated_boxes' debug pictures and graspflow detector eval --pictures.
#pragma once

#include <opencv2/core.hpp>

#include "mixed/average_precision.h"

namespace graspflow::mixed {

/// The colour (BGR) each kind is drawn in.
cv::Scalar kind_colour(ObjectKind kind);

void draw_box(cv::Mat& bgr, const rotated_box::Box& box, const cv::Scalar& colour, int thickness);

/// The box in its kind's colour, labelled "kind score".
void draw_detection(cv::Mat& bgr, const Detection& detection);

}  // namespace graspflow::mixed
