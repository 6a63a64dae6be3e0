// Source 000 gives its lengths in pixels of 3312x4416 images (section V, footnote 7). A stage
// scales such a length by the ratio of the image diagonals, so the same parameter values
// work at any resolution: at the default 1632x1224 a length is multiplied by 0.370.
#pragma once

#include <cmath>

#include <opencv2/core.hpp>

namespace graspflow::vision {

inline double paper_scale(cv::Size image) {
  return std::hypot(image.width, image.height) / std::hypot(3312.0, 4416.0);
}

inline double paper_pixels(double px_at_paper_size, cv::Size image) {
  return px_at_paper_size * paper_scale(image);
}

}  // namespace graspflow::vision
