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
  c.settings<Settings>();
  return c;
}

void VideoSource::Settings::declare(SettingList<Settings>& s) {
  s.add(&Settings::path, "path", "", "the video file (required)");
  s.add(&Settings::frames, "frames", "frames", "at most this many frames; 0 for all").at_least(0);
}

Status VideoSource::open(const Params& p) {
  settings_ = read_settings<Settings>(p);
  if (settings_.path.empty()) return Status::error("parameter 'path' is required: the video file");
  if (!std::filesystem::exists(settings_.path)) return Status::error(settings_.path + ": no such file");
  if (!video_.open(settings_.path)) return Status::error(settings_.path + ": OpenCV cannot open it as a video");
  log_note("capture.video: " + settings_.path + " is one camera; the stages that need the stereo pair are skipped on every frame");
  return Status::ok();
}

Status VideoSource::process(FrameContext& frame) {
  cv::Mat image;
  if ((settings_.frames > 0 && produced_ >= settings_.frames) || !video_.read(image) || image.empty()) {
    frame.end_of_stream();
    return Status::ok();
  }
  if (image.channels() == 1) cv::cvtColor(image, image, cv::COLOR_GRAY2BGR);
  frame.out("left", Image{image, settings_.path + "#" + std::to_string(produced_)});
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
