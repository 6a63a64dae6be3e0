#include "stages/capture/video.h"

#include <cmath>
#include <cstdlib>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "engine/log.h"
#include "engine/registry.h"
#include "stages/opencv_threads.h"
#include "stages/capture/stereo_calibration.h"
#include "stages/payload/image.h"

namespace graspflow::vision {

Contract VideoSource::contract() {
  Contract c("capture.video",
             "The frames of a video file, one camera: stereo stages are skipped; a file cut short fails");
  c.output<Image>("left", "the frame");
  c.output<Image>("right", "side by side: the right image; else nothing (one camera)");
  c.output<StereoRig>("rig", "side by side: the rectified rig; else nothing (one camera)");
  c.output<FrameInfo>("info", "the frame's number in the file, and the grip from `grips` when given");
  c.settings<Settings>();
  return c;
}

void VideoSource::Settings::declare(SettingList<Settings>& s) {
  s.add(&Settings::path, "path", "", "the video file (required)");
  s.add(&Settings::frames, "frames", "frames", "at most this many frames; 0 for all").at_least(0);
  s.add(&Settings::start_frame, "start_frame", "frames", "the first frame to send, counted from 0").at_least(0);
  s.add(&Settings::start_s, "start_s", "s", "or the first frame at this time in the video; -1: unset").at_least(-1);
  s.add(&Settings::allow_truncated, "allow_truncated", "",
        "end with a warning, not an error, when the file holds fewer frames than it declares");
  s.add(&Settings::side_by_side, "side_by_side", "", "each frame holds the left and right images side by side");
  s.add(&Settings::calibration, "calibration", "",
        "the stereo calibration of a side-by-side video: OpenCV .yml, a ZED .conf, or a ROS pair \"left.yaml,right.yaml\"");
  s.add(&Settings::grips, "grips", "", "a grip track file: where the robot holds the cloth, per frame (docs/stages.md)");
}

Status VideoSource::open(const Params& p) {
  settings_ = read_settings<Settings>(p);
  use_engine_threads_only();  // the side-by-side halves are remapped on the source's thread
  const std::string& path = settings_.path;
  if (path.empty()) return Status::error("parameter 'path' is required: the video file");
  if (!std::filesystem::exists(path)) return Status::error(path + ": no such file");
  if (settings_.start_s >= 0 && settings_.start_frame > 0)
    return Status::error("start_frame and start_s both given: say where to begin once");
  if (!settings_.grips.empty()) {
    auto track = GripTrack::read(settings_.grips);
    if (!track) return track.status();
    grips_ = std::move(*track);
  }
  // FFmpeg's decoder messages ("[hevc @ 0x...] Invalid NAL unit size") are not what a user
  // should read first; the stage says what went wrong. A user who wants them sets the variable.
  setenv("OPENCV_FFMPEG_LOGLEVEL", "-8", /*overwrite=*/0);
  // FFmpeg only: the other backends' fallbacks on a file FFmpeg refused print their own noise.
  if (!video_.open(path, cv::CAP_FFMPEG))
    return Status::error(path + ": FFmpeg cannot read it as a video (not a video, or cut short before its index: "
                                "an MP4 written without 'faststart' keeps its index at the end)");
  declared_ = std::max<int64_t>(0, std::llround(video_.get(cv::CAP_PROP_FRAME_COUNT)));
  start_ = settings_.start_frame;
  if (settings_.start_s >= 0) {
    const double fps = video_.get(cv::CAP_PROP_FPS);
    if (!(fps > 0)) return Status::error(path + ": start_s needs the frame rate, and the file declares none");
    start_ = std::llround(settings_.start_s * fps);
  }
  if (declared_ > 0 && start_ >= declared_)
    return Status::error(path + ": starts at frame " + std::to_string(start_) + ", past its end: it declares " +
                         std::to_string(declared_) + " frames (0 to " + std::to_string(declared_ - 1) + ")");
  // Skipped by reading, not seeking: a seek lands on a key frame, and the count of frames read
  // is then exact for the truncation check.
  for (; next_ < start_; ++next_)
    if (!video_.grab())
      return Status::error(path + ": read " + std::to_string(next_) + " of " + std::to_string(declared_) +
                           " frames before start frame " + std::to_string(start_) +
                           ": the file is truncated or corrupt at frame " + std::to_string(next_));
  if (settings_.side_by_side) {
    if (settings_.calibration.empty())
      return Status::error("side_by_side needs a calibration: the stereo pair's, OpenCV .yml, a ZED .conf or a ROS pair");
    const int width = static_cast<int>(video_.get(cv::CAP_PROP_FRAME_WIDTH));
    const int height = static_cast<int>(video_.get(cv::CAP_PROP_FRAME_HEIGHT));
    if (width % 2 != 0) return Status::error(path + ": is " + std::to_string(width) + " px wide: side by side needs an even width");
    if (Status s = read_stereo_calibration(settings_.calibration, cv::Size(width / 2, height), rig_, maps_); !s.is_ok())
      return s;
    if (rig_.size != cv::Size(width / 2, height))
      return Status::error(settings_.calibration + ": is for " + std::to_string(rig_.size.width) + "x" +
                           std::to_string(rig_.size.height) + " images, but each half of " + path + " is " +
                           std::to_string(width / 2) + "x" + std::to_string(height));
  } else if (!settings_.calibration.empty()) {
    return Status::error("a calibration is for a side-by-side video: set side_by_side: true, or leave calibration out");
  } else {
    log_note("capture.video: " + path + " is one camera; the stages that need the stereo pair are skipped on every frame");
  }
  return Status::ok();
}

Status VideoSource::process(FrameContext& frame) {
  if (ended_ || (settings_.frames > 0 && produced_ >= settings_.frames)) {
    frame.end_of_stream();
    return Status::ok();
  }
  cv::Mat image;
  if (!video_.read(image) || image.empty()) return end_of_file(frame);
  if (image.channels() == 1) cv::cvtColor(image, image, cv::COLOR_GRAY2BGR);
  frame.set_source_seq(static_cast<uint64_t>(next_));
  const std::string name = settings_.path + "#" + std::to_string(next_);
  if (settings_.side_by_side) {
    const int half = image.cols / 2;
    cv::Mat left = image(cv::Rect(0, 0, half, image.rows)).clone(), right = image(cv::Rect(half, 0, half, image.rows)).clone();
    rectify_pair(maps_, left, right);
    image = left;
    frame.out("right", Image{right, name + " right"});
    frame.out("rig", rig_);
  }
  frame.out("left", Image{image, name});
  FrameInfo info;
  info.index = static_cast<int>(next_);
  if (grips_)
    if (auto grip = grips_->at(next_)) info.grips.push_back(*grip);
  frame.out("info", info);
  ++next_;
  ++produced_;
  return Status::ok();
}

Status VideoSource::end_of_file(FrameContext& frame) {
  ended_ = true;  // a graph that goes on after errors ends here, not on a second read
  if (declared_ == 0 || next_ >= declared_) {
    if (produced_ == 0) return Status::error(settings_.path + ": no frame could be read");
    frame.end_of_stream();
    return Status::ok();
  }
  const std::string message = settings_.path + ": read " + std::to_string(next_) + " of " + std::to_string(declared_) +
                              " frames: the file is truncated or corrupt at frame " + std::to_string(next_);
  if (!settings_.allow_truncated) return Status::error(message);
  log_note("capture.video: " + message + " (allow_truncated: ending there)");
  frame.end_of_stream();
  return Status::ok();
}

Status VideoSource::close() {
  video_.release();
  return Status::ok();
}

}  // namespace graspflow::vision

GRASPFLOW_REGISTER_STAGE(graspflow::vision::VideoSource)
