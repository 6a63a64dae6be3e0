// The data set of spread garments on disk (graspflow synth --scene spread_garments writes it,
// graspflow garments train and eval read it; docs/garments.md):
//
//   DIR/dataset.yml          what made it: kind spread_garments, seed, size, cm_per_px, counts
//   DIR/images/NNNNNN.png    bird's-eye images (png or jpg)
//   DIR/truth/NNNNNN.yml     per image: category, cm_per_px, cloth, landmarks (name, x, y in px),
//                            outline (the garment's whole outline, px, clockwise)
#pragma once

#include <string>
#include <vector>

#include "garment/model.h"

namespace graspflow::garment {

struct GarmentSample {
  std::string image;  ///< the image file's path
  std::string truth;  ///< the truth file's path
  LabelledOutline shape;
  double cm_per_px = 0;
  std::string cloth;
};

/// The true outline as a mask of an image of `size` (255 inside): what a segmentation is scored
/// against.
cv::Mat outline_mask(const LabelledOutline& shape, cv::Size size);

/// Writes one truth file; the landmarks are named by the category's topology.
Status write_truth(const std::string& path, const GarmentSample& sample);

/// Every image of the data set with its truth, in name order. An error names the file: a truth
/// file missing for an image, a category unknown, a landmark count that is not the model's.
Result<std::vector<GarmentSample>> read_dataset(const std::string& dir);

}  // namespace graspflow::garment
