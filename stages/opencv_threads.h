// The engine's workers are where graspflow's parallelism comes from. OpenCV's own thread pool
// would start as many threads again inside each call and oversubscribe the two cores, so every
// stage that calls OpenCV turns it off when it opens.
#pragma once

#include <opencv2/core/utility.hpp>

namespace graspflow::vision {

inline void use_engine_threads_only() { cv::setNumThreads(1); }

}  // namespace graspflow::vision
