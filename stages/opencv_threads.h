// The engine's workers are where graspflow's parallelism comes from. OpenCV's own thread pool
// would start as many threads again inside each call and oversubscribe the two cores, so every
// stage that calls OpenCV turns it off when it opens.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>

namespace graspflow::vision {

inline void use_engine_threads_only() {
  cv::setNumThreads(1);
  // OpenCV makes the object behind cv::Mat::zeros and ones on first use, lazily; made by two
  // workers at once, the header's inline reads of it race with the library's write
  // (ThreadSanitizer saw it in grasp.outline). Made here, on the thread that opens the stages.
  (void)cv::Mat(cv::Mat::zeros(1, 1, CV_8U));
}

}  // namespace graspflow::vision
