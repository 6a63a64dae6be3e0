#include "stages/capture/rgbd_dir.h"

#include <filesystem>

#include <opencv2/imgcodecs.hpp>
#include <yaml-cpp/yaml.h>

#include "engine/registry.h"
#include "stages/opencv_threads.h"
#include "stages/capture/stereo_calibration.h"
#include "stages/capture/stereo_dir.h"

namespace graspflow::vision {

namespace fs = std::filesystem;

Result<Intrinsics> Intrinsics::read(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    return Status::error(path + ": no such file (the camera's intrinsics)");
  } catch (const YAML::Exception& e) {
    return Status::error(path + ":" + std::to_string(e.mark.line + 1) + ": not YAML or JSON: " + e.msg);
  }
  Intrinsics k;
  if (root["camera_matrix"] || root["K"] || root["k"]) {  // ROS camera_calibration's file, or a CameraInfo
    CameraInfo info;
    if (Status s = read_camera_info(path, info); !s.is_ok()) return s;
    k.fx = info.K.at<double>(0, 0);
    k.cx = info.K.at<double>(0, 2);
    k.fy = info.K.at<double>(1, 1);
    k.cy = info.K.at<double>(1, 2);
    k.width = info.size.width;
    k.height = info.size.height;
    if (!(k.fx > 0) || !(k.fy > 0)) return Status::error(path + ": the focal lengths must be positive");
    return k;
  }
  try {
    auto size = [&](const char* w, const char* h) {
      if (root[w] && root[h]) {
        k.width = root[w].as<int>();
        k.height = root[h].as<int>();
      }
    };
    if (root["fx"]) {  // this project's
      k.fx = root["fx"].as<double>();
      k.fy = root["fy"].as<double>();
      k.cx = root["cx"].as<double>();
      k.cy = root["cy"].as<double>();
      size("width", "height");
    } else if (root["focal_lengths_in_pixels"]) {  // the ICRA 2024 cloth competition's
      k.fx = root["focal_lengths_in_pixels"]["fx"].as<double>();
      k.fy = root["focal_lengths_in_pixels"]["fy"].as<double>();
      k.cx = root["principal_point_in_pixels"]["cx"].as<double>();
      k.cy = root["principal_point_in_pixels"]["cy"].as<double>();
      if (root["image_resolution"]) {
        k.width = root["image_resolution"]["width"].as<int>();
        k.height = root["image_resolution"]["height"].as<int>();
      }
    } else {
      return Status::error(path + ": no intrinsics found: expected fx/fy/cx/cy, camera_matrix (ROS calibration), "
                                  "K (ROS CameraInfo) or focal_lengths_in_pixels");
    }
  } catch (const std::exception& e) {
    return Status::error(path + ": intrinsics that cannot be read: " + e.what());
  }
  if (!(k.fx > 0) || !(k.fy > 0)) return Status::error(path + ": the focal lengths must be positive");
  return k;
}

Contract RgbdDirSource::contract() {
  Contract c("capture.rgbd_dir", "A recorded RGB-D sequence: colour, 16-bit depth and intrinsics in a folder");
  c.output<Image>("left", "the colour image");
  c.output<DepthImage>("depth", "the depth registered to it, metres, with the intrinsics");
  c.output<FrameInfo>("info", "the frame's index, and its grips when frames.yml or grips gives them");
  c.settings<Settings>();
  return c;
}

void RgbdDirSource::Settings::declare(SettingList<Settings>& s) {
  s.add(&Settings::dir, "dir", "", "the sequence's folder (required)");
  s.add(&Settings::intrinsics, "intrinsics", "", "the intrinsics file, relative to dir");
  s.add(&Settings::depth_unit_mm, "depth_unit_mm", "mm", "millimetres per depth unit").range(1e-3, 1e3);
  s.add(&Settings::frames, "frames", "frames", "at most this many frames; 0 for all").at_least(0);
  s.add(&Settings::grips, "grips", "", "a grip track file, instead of frames.yml's grips");
}

Status RgbdDirSource::open(const Params& params) {
  settings_ = read_settings<Settings>(params);
  use_engine_threads_only();
  if (settings_.dir.empty()) return Status::error("parameter 'dir' is required: the sequence's folder");
  std::vector<long> color_numbers, depth_numbers;
  const std::string color_dir = (fs::path(settings_.dir) / "color").string();
  const std::string depth_dir = (fs::path(settings_.dir) / "depth").string();
  if (Status s = StereoDirSource::list_images(color_dir, color_, color_numbers); !s.is_ok()) return s;
  if (Status s = StereoDirSource::list_images(depth_dir, depth_, depth_numbers); !s.is_ok()) return s;
  for (size_t i = 0; i < std::min(color_.size(), depth_.size()); ++i)
    if (color_numbers[i] != depth_numbers[i])
      return Status::error(color_[i] + ": has no depth image of the same number (the next depth one is " + depth_[i] +
                           ")");
  if (color_.size() != depth_.size())
    return Status::error(settings_.dir + ": " + std::to_string(color_.size()) + " colour images but " +
                         std::to_string(depth_.size()) + " depth images");
  auto intrinsics = Intrinsics::read((fs::path(settings_.dir) / settings_.intrinsics).string());
  if (!intrinsics) return intrinsics.status();
  intrinsics_ = *intrinsics;
  if (Status s = StereoDirSource::read_frame_info((fs::path(settings_.dir) / "frames.yml").string(), color_.size(), info_);
      !s.is_ok())
    return s;
  if (!settings_.grips.empty()) {
    auto track = GripTrack::read(settings_.grips);
    if (!track) return track.status();
    for (auto& info : info_) {
      info.grips.clear();
      if (auto grip = track->at(info.index)) info.grips.push_back(*grip);
    }
  }
  const auto limit = static_cast<size_t>(settings_.frames);
  count_ = limit == 0 ? color_.size() : std::min(limit, color_.size());
  return Status::ok();
}

Status RgbdDirSource::process(FrameContext& frame) {
  if (next_ >= count_) {
    frame.end_of_stream();
    return Status::ok();
  }
  const size_t i = next_++;
  std::string why;
  for (const std::string* path : {&color_[i], &depth_[i]})
    if (!StereoDirSource::complete_image_file(*path, why)) return Status::error(*path + ": " + why);
  cv::Mat color = cv::imread(color_[i], cv::IMREAD_COLOR);
  if (color.empty()) return Status::error(color_[i] + ": cannot be decoded");
  cv::Mat raw = cv::imread(depth_[i], cv::IMREAD_UNCHANGED);
  if (raw.empty()) return Status::error(depth_[i] + ": cannot be decoded");
  if (raw.type() != CV_16UC1)
    return Status::error(depth_[i] + ": is not a 16-bit single-channel image: a depth image holds 16-bit depth units "
                                     "(millimetres unless depth_unit_mm says otherwise)");
  if (raw.size() != color.size())
    return Status::error(depth_[i] + ": is " + std::to_string(raw.cols) + "x" + std::to_string(raw.rows) +
                         " but its colour image is " + std::to_string(color.cols) + "x" + std::to_string(color.rows) +
                         " (the depth must be registered to the colour camera)");
  if (intrinsics_.width > 0 && (color.cols != intrinsics_.width || color.rows != intrinsics_.height))
    return Status::error(color_[i] + ": is " + std::to_string(color.cols) + "x" + std::to_string(color.rows) +
                         " but the intrinsics are for " + std::to_string(intrinsics_.width) + "x" +
                         std::to_string(intrinsics_.height));
  DepthImage depth;
  raw.convertTo(depth.metres, CV_32F, settings_.depth_unit_mm / 1000.0);
  depth.fx = intrinsics_.fx;
  depth.fy = intrinsics_.fy;
  depth.cx = intrinsics_.cx;
  depth.cy = intrinsics_.cy;
  depth.source = depth_[i];
  frame.out("left", Image{color, color_[i]});
  frame.out("depth", std::move(depth));
  frame.out("info", info_[i]);
  return Status::ok();
}

}  // namespace graspflow::vision

GRASPFLOW_REGISTER_STAGE(graspflow::vision::RgbdDirSource)
