#include "stages/capture/video.h"

#include <filesystem>

#include <opencv2/imgproc.hpp>

#include "engine/log.h"
#include "engine/registry.h"
#include "stages/payload/image.h"

namespace graspflow::vision {

Contract VideoSource::contract() {
  Contract c("capture.video", "The frames of a video file, one camera: stereo stages are skipped");
  c.output<Image>("left", "the frame");
  c.output<Image>("right", "carries nothing: one camera");
  c.output<StereoRig>("rig", "carries nothing: one camera");
  c.output<FrameInfo>("info", "the frame's index");
  c.param_string("path", "", "", "the video file (required)");
  c.param_int("frames", 0, "frames", "at most this many frames; 0 for all").at_least(0);
  return c;
}

Status VideoSource::open(const Params& p) {
  path_ = p.get_string("path");
  limit_ = p.get_int("frames");
  if (path_.empty()) return Status::error("parameter 'path' is required: the video file");
  if (!std::filesystem::exists(path_)) return Status::error(path_ + ": no such file");
  if (!video_.open(path_)) return Status::error(path_ + ": OpenCV cannot open it as a video");
  log_note("capture.video: " + path_ + " is one camera; the stages that need the stereo pair are skipped on every frame");
  return Status::ok();
}

Status VideoSource::process(FrameContext& frame) {
  cv::Mat image;
  if ((limit_ > 0 && produced_ >= limit_) || !video_.read(image) || image.empty()) {
    frame.end_of_stream();
    return Status::ok();
  }
  if (image.channels() == 1) cv::cvtColor(image, image, cv::COLOR_GRAY2BGR);
  frame.out("left", Image{image, path_ + "#" + std::to_string(produced_)});
  FrameInfo info;
  info.index = static_cast<int>(produced_++);
  frame.out("info", info);
  return Status::ok();
}

Status VideoSource::close() {
  video_.release();
  return Status::ok();
}

}  // namespace graspflow::vision

GRASPFLOW_REGISTER_STAGE(graspflow::vision::VideoSource)
