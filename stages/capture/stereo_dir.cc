#include "stages/capture/stereo_dir.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <regex>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "engine/registry.h"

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
  s.add(&Settings::calibration, "calibration", "", "the calibration file, relative to dir");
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

Status StereoDirSource::read_calibration(const std::string& path, StereoRig& rig, cv::Mat maps[4]) {
  cv::FileStorage fs_in;
  try {
    if (!fs_in.open(path, cv::FileStorage::READ)) return Status::error(path + ": cannot open the calibration");
  } catch (const cv::Exception& e) {
    return Status::error(path + ": not an OpenCV FileStorage file: " + e.msg);
  }
  const auto mat = [&](const char* key, int rows, int cols, cv::Mat& out) -> Status {
    fs_in[key] >> out;
    if (out.empty()) return Status::error(path + ": missing '" + key + "'");
    if (out.rows != rows || out.cols != cols)
      return Status::error(path + ": '" + key + "' must be " + std::to_string(rows) + "x" + std::to_string(cols) +
                           ", is " + std::to_string(out.rows) + "x" + std::to_string(out.cols));
    out.convertTo(out, CV_64F);
    if (!cv::checkRange(out)) return Status::error(path + ": '" + key + "' has a non-finite value");
    return Status::ok();
  };
  int width = 0, height = 0;
  fs_in["image_width"] >> width;
  fs_in["image_height"] >> height;
  if (width <= 0 || height <= 0) return Status::error(path + ": missing or bad 'image_width' / 'image_height'");
  rig.size = cv::Size(width, height);

  if (!fs_in["P1"].empty()) {
    // Already rectified: the geometry follows from the projection matrices.
    cv::Mat P1, P2;
    for (auto [key, m] : {std::pair{"P1", &P1}, std::pair{"P2", &P2}})
      if (Status s = mat(key, 3, 4, *m); !s.is_ok()) return s;
    rig.focal_px = P1.at<double>(0, 0);
    rig.cx = P1.at<double>(0, 2);
    rig.cy = P1.at<double>(1, 2);
    rig.baseline_m = -P2.at<double>(0, 3) / P2.at<double>(0, 0);
    for (int i = 0; i < 4; ++i) maps[i].release();
  } else {
    cv::Mat K1, D1, K2, D2, R, T;
    for (auto [key, m, rows, cols] : {std::tuple{"K1", &K1, 3, 3}, std::tuple{"K2", &K2, 3, 3},
                                      std::tuple{"R", &R, 3, 3}, std::tuple{"T", &T, 3, 1}})
      if (Status s = mat(key, rows, cols, *m); !s.is_ok()) return s;
    for (auto [key, m] : {std::pair{"D1", &D1}, std::pair{"D2", &D2}}) {
      fs_in[key] >> *m;
      if (m->empty()) return Status::error(path + ": missing '" + key + "'");
      m->convertTo(*m, CV_64F);
    }
    cv::Mat R1, R2, P1, P2, Q;
    try {
      cv::stereoRectify(K1, D1, K2, D2, rig.size, R, T, R1, R2, P1, P2, Q, cv::CALIB_ZERO_DISPARITY, 0);
      cv::initUndistortRectifyMap(K1, D1, R1, P1, rig.size, CV_32FC1, maps[0], maps[1]);
      cv::initUndistortRectifyMap(K2, D2, R2, P2, rig.size, CV_32FC1, maps[2], maps[3]);
    } catch (const cv::Exception& e) {
      return Status::error(path + ": the calibration cannot be rectified: " + e.msg);
    }
    rig.focal_px = P1.at<double>(0, 0);
    rig.cx = P1.at<double>(0, 2);
    rig.cy = P1.at<double>(1, 2);
    rig.baseline_m = -P2.at<double>(0, 3) / P2.at<double>(0, 0);
  }
  if (!(rig.focal_px > 0) || !(rig.baseline_m > 0))
    return Status::error(path + ": the focal length and baseline must be positive (left camera first)");
  rig.set_q_from_geometry();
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
  const std::string calibration = (fs::path(settings_.dir) / settings_.calibration).string();
  // A cut-short or malformed matrix makes OpenCV's reader assert; say which file it was.
  Status calibrated = Status::ok();
  try {
    calibrated = read_calibration(calibration, rig_, maps_);
  } catch (const cv::Exception& e) {
    calibrated = Status::error(calibration + ": a value OpenCV cannot read (a matrix cut short?): " + e.err);
  }
  if (!calibrated.is_ok()) return calibrated;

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
  if (!maps_[0].empty()) {
    cv::Mat l, r;
    cv::remap(left, l, maps_[0], maps_[1], cv::INTER_LINEAR);
    cv::remap(right, r, maps_[2], maps_[3], cv::INTER_LINEAR);
    left = l;
    right = r;
  }
  frame.out("left", Image{left, left_[i]});
  frame.out("right", Image{right, right_[i]});
  frame.out("rig", rig_);
  frame.out("info", info_[i]);
  return Status::ok();
}

}  // namespace graspflow::vision

GRASPFLOW_REGISTER_STAGE(graspflow::vision::StereoDirSource)
