#include "stages/capture/image_dir.h"

#include <algorithm>

#include <opencv2/imgcodecs.hpp>

#include "engine/registry.h"
#include "stages/capture/stereo_dir.h"
#include "stages/opencv_threads.h"

namespace graspflow::vision {

Contract ImageDirSource::contract() {
  Contract c("capture.image_dir", "The numbered images of one folder, one frame each, in order");
  c.output<Image>("image", "the image, BGR");
  c.output<FrameInfo>("info", "the frame's index: the file's number");
  c.settings<Settings>();
  return c;
}

void ImageDirSource::Settings::declare(SettingList<Settings>& s) {
  s.add(&Settings::dir, "dir", "", "the folder (required)");
  s.add(&Settings::frames, "frames", "frames", "at most this many frames; 0 for all").at_least(0);
  s.add(&Settings::start, "start", "files", "skip this many files first").at_least(0);
}

Status ImageDirSource::open(const Params& params) {
  settings_ = read_settings<Settings>(params);
  use_engine_threads_only();
  if (settings_.dir.empty()) return Status::error("parameter 'dir' is required: the images' folder");
  if (Status s = StereoDirSource::list_images(settings_.dir, files_, numbers_); !s.is_ok()) return s;
  next_ = std::min(files_.size(), static_cast<size_t>(settings_.start));
  end_ = settings_.frames == 0 ? files_.size() : std::min(files_.size(), next_ + static_cast<size_t>(settings_.frames));
  if (next_ >= end_)
    return Status::error(settings_.dir + ": start " + std::to_string(settings_.start) + " leaves none of its " +
                         std::to_string(files_.size()) + " images");
  return Status::ok();
}

Status ImageDirSource::process(FrameContext& frame) {
  if (next_ >= end_) {
    frame.end_of_stream();
    return Status::ok();
  }
  const size_t i = next_++;
  std::string why;
  if (!StereoDirSource::complete_image_file(files_[i], why)) return Status::error(files_[i] + ": " + why);
  cv::Mat bgr = cv::imread(files_[i], cv::IMREAD_COLOR);
  if (bgr.empty()) return Status::error(files_[i] + ": cannot be decoded");
  FrameInfo info;
  info.index = static_cast<int>(numbers_[i]);
  frame.out("image", Image{std::move(bgr), files_[i]});
  frame.out("info", std::move(info));
  return Status::ok();
}

std::string ImageDirSource::report() const {
  return "read " + std::to_string(next_ - std::min(next_, static_cast<size_t>(settings_.start))) + " images of " +
         settings_.dir;
}

}  // namespace graspflow::vision

GRASPFLOW_REGISTER_STAGE(graspflow::vision::ImageDirSource)
