// A spread garment's landmarks (source 003, section 4.2): what garment.landmarks finds.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "engine/packet.h"

namespace graspflow::vision {

struct GarmentLandmark {
  std::string name;        ///< the model's vertex: top_left, left_armpit, crotch, ...
  cv::Point2d pixel;       ///< in the image
  cv::Point2d table_m;     ///< on the table plane, metres (x along the image's x, y along its y, 0 below the image centre)
  /// Approach directions for grasping the edge here (source 003 section 3.4), radians in the
  /// plane as atan2 with y down, closest to perpendicular to the edge first.
  std::vector<double> grasp_approaches;
};

struct GarmentLandmarks {
  std::string category;                  ///< the model matched
  double cost = 0;                       ///< its matching cost (Eq. 3 to 5 summed)
  std::vector<GarmentLandmark> landmarks;  ///< clockwise, as the model names them
  std::vector<cv::Point2d> contour;      ///< the simplified contour matched, px
  /// Every model tried and its cost, lowest first (the category is the first when not given).
  std::vector<std::pair<std::string, double>> costs;
};

}  // namespace graspflow::vision

GRASPFLOW_PORT_TYPE(graspflow::vision::GarmentLandmarks, "garment_landmarks")
