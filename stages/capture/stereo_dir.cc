#include "stages/capture/stereo_dir.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "engine/registry.h"
#include "stages/capture/stereo_calibration.h"

namespace graspflow::vision {

namespace fs = std::filesystem;

Contract StereoDirSource::contract() {
  Contract c("capture.stereo_dir", "A recorded stereo sequence: numbered left/right images and a calibration");
  c.implements("source 000, section IV (the high-resolution stereo pair)");
  c.output<Image>("left", "the left image, rectified");
  c.output<Image>("right", "the right image, rectified");
  c.output<StereoRig>("rig", "the rectified stereo geometry");
  c.output<FrameInfo>("info", "the frame's index and recorded rotation");
  c.settings<Settings>();
  return c;
}

void StereoDirSource::Settings::declare(SettingList<Settings>& s) {
  s.add(&Settings::dir, "dir", "", "the sequence's folder (required)");
  s.add(&Settings::calibration, "calibration", "",
        "the calibration, relative to dir: OpenCV .yml, a ZED .conf, or a ROS pair \"left.yaml,right.yaml\"");
  s.add(&Settings::frames, "frames", "frames", "at most this many frames; 0 for all").at_least(0);
}

bool StereoDirSource::complete_image_file(const std::string& path, std::string& why) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  const auto size = static_cast<long>(in.tellg());
  if (!in || size < 8) {
    why = "is empty or unreadable";
    return false;
  }
  unsigned char head[4] = {}, tail[12] = {};
  in.seekg(0);
  in.read(reinterpret_cast<char*>(head), 4);
  in.seekg(size - 12);
  in.read(reinterpret_cast<char*>(tail), 12);
  if (head[0] == 0x89 && head[1] == 'P') {  // PNG ends with the IEND chunk
    if (std::equal(tail + 4, tail + 8, "IEND")) return true;
    why = "is truncated (no PNG IEND chunk at its end)";
    return false;
  }
  if (head[0] == 0xFF && head[1] == 0xD8) {  // JPEG ends with the EOI marker
    if (tail[10] == 0xFF && tail[11] == 0xD9) return true;
    why = "is truncated (no JPEG end-of-image marker)";
    return false;
  }
  why = "is neither PNG nor JPEG";
  return false;
}

Status StereoDirSource::list_images(const std::string& dir, std::vector<std::string>& files,
                                    std::vector<long>& numbers) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return Status::error(dir + ": no such folder");
  static const std::regex numbered(R"((\d+)\D*\.(png|jpg|jpeg|PNG|JPG|JPEG)$)");
  std::vector<std::pair<long, std::string>> found;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (!entry.is_regular_file()) continue;
    const std::string name = entry.path().filename().string();
    std::smatch m;
    if (!std::regex_search(name, m, numbered)) continue;
    found.emplace_back(std::stol(m[1]), entry.path().string());
  }
  std::sort(found.begin(), found.end());
  for (size_t i = 1; i < found.size(); ++i)
    if (found[i].first == found[i - 1].first)
      return Status::error(found[i].second + ": has the same number as " + found[i - 1].second);
  files.clear();
  numbers.clear();
  for (auto& [n, f] : found) numbers.push_back(n), files.push_back(f);
  if (files.empty()) return Status::error(dir + ": no numbered PNG or JPEG images");
  return Status::ok();
}

Status StereoDirSource::read_frame_info(const std::string& meta, size_t count, std::vector<FrameInfo>& info) {
  info.assign(count, FrameInfo{});
  for (size_t i = 0; i < info.size(); ++i) info[i].index = static_cast<int>(i);
  if (!fs::exists(meta)) return Status::ok();
  cv::FileStorage in(meta, cv::FileStorage::READ);
  cv::FileNode frames = in["frames"];
  if (!frames.isSeq()) return Status::error(meta + ": expected 'frames:' with a list");
  for (const auto& node : frames) {
    int index = -1;
    node["index"] >> index;
    if (index < 0 || index >= static_cast<int>(info.size()))
      return Status::error(meta + ": frame index " + std::to_string(index) + " has no images");
    if (!node["rotation_deg"].empty()) {
      node["rotation_deg"] >> info[index].rotation_deg;
      info[index].has_rotation = true;
    }
    if (!node["grips"].empty()) {
      std::vector<float> xy;
      node["grips"] >> xy;
      if (xy.size() % 2 != 0) return Status::error(meta + ": frame " + std::to_string(index) + ": grips must be x, y pairs");
      for (size_t g = 0; g + 1 < xy.size(); g += 2) info[index].grips.emplace_back(xy[g], xy[g + 1]);
    }
  }
  return Status::ok();
}

Status StereoDirSource::open(const Params& params) {
  settings_ = read_settings<Settings>(params);
  if (settings_.dir.empty()) return Status::error("parameter 'dir' is required: the sequence's folder");
  std::vector<long> left_numbers, right_numbers;
  if (Status s = list_images((fs::path(settings_.dir) / "left").string(), left_, left_numbers); !s.is_ok()) return s;
  if (Status s = list_images((fs::path(settings_.dir) / "right").string(), right_, right_numbers); !s.is_ok()) return s;
  for (size_t i = 0; i < std::min(left_.size(), right_.size()); ++i)
    if (left_numbers[i] != right_numbers[i])
      return Status::error(left_[i] + ": has no right image of the same number (the next right one is " + right_[i] +
                           ")");
  if (left_.size() != right_.size())
    return Status::error(settings_.dir + ": " + std::to_string(left_.size()) + " left images but " +
                         std::to_string(right_.size()) + " right images");
  // The calibration, relative to dir; a ROS pair names two files.
  std::string calibration;
  std::stringstream names(settings_.calibration);
  for (std::string name; std::getline(names, name, ',');)
    calibration += (calibration.empty() ? "" : ",") + (fs::path(settings_.dir) / name).string();
  // A ZED calibration holds every resolution: the images say which.
  const cv::Size size = settings_.calibration.size() > 5 && settings_.calibration.rfind(".conf") == settings_.calibration.size() - 5
                            ? cv::imread(left_.front(), cv::IMREAD_COLOR).size()
                            : cv::Size();
  if (Status s = read_stereo_calibration(calibration, size, rig_, maps_); !s.is_ok()) return s;

  if (Status s = read_frame_info((fs::path(settings_.dir) / "frames.yml").string(), left_.size(), info_); !s.is_ok())
    return s;
  const auto limit = static_cast<size_t>(settings_.frames);
  count_ = limit == 0 ? left_.size() : std::min(limit, left_.size());
  return Status::ok();
}

Status StereoDirSource::read(const std::string& path, cv::Mat& out) const {
  std::string why;
  if (!complete_image_file(path, why)) return Status::error(path + ": " + why);
  out = cv::imread(path, cv::IMREAD_COLOR);
  if (out.empty()) return Status::error(path + ": cannot be decoded");
  if (out.size() != rig_.size)
    return Status::error(path + ": is " + std::to_string(out.cols) + "x" + std::to_string(out.rows) +
                         " but the calibration is for " + std::to_string(rig_.size.width) + "x" +
                         std::to_string(rig_.size.height));
  return Status::ok();
}

Status StereoDirSource::process(FrameContext& frame) {
  if (next_ >= count_) {
    frame.end_of_stream();
    return Status::ok();
  }
  const size_t i = next_++;
  cv::Mat left, right;
  if (Status s = read(left_[i], left); !s.is_ok()) return s;
  if (Status s = read(right_[i], right); !s.is_ok()) return s;
  rectify_pair(maps_, left, right);
  frame.out("left", Image{left, left_[i]});
  frame.out("right", Image{right, right_[i]});
  frame.out("rig", rig_);
  frame.out("info", info_[i]);
  return Status::ok();
}

}  // namespace graspflow::vision

GRASPFLOW_REGISTER_STAGE(graspflow::vision::StereoDirSource)
