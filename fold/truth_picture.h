// The cloth as the simulated world's truth has it, drawn for people (fold --pictures): a view
// from above and one from the side, each quarter of the towel in its own colour and its corners
// numbered, so that where a fold drags, creeps or slides apart shows at a glance. A diagnostic,
// never an input to the procedure (which sees only the cameras).
#pragma once

#include <string>

#include <opencv2/core.hpp>

#include "graspflow_msgs/towel_truth_t.hpp"

namespace graspflow::fold {

struct TruthView {
  cv::Vec2d low{0.2, 0.15}, high{1.0, 0.95};  ///< the x-y box drawn from above (the folding table)
  double floor_z = 0.70, ceiling_z = 1.10;    ///< the side view's heights
  cv::Vec2d side_axis{1, 0};                  ///< the side view's horizontal: this x-y direction
  double px_per_m = 600;
};

/// Both views side by side, `caption` written over them.
cv::Mat draw_towel_truth(const graspflow_msgs::towel_truth_t& towel, const TruthView& view, const std::string& caption);

}  // namespace graspflow::fold
