#include "eval/dataset.h"

#include <algorithm>
#include <cmath>

#include <opencv2/core/persistence.hpp>

namespace graspflow::eval {

cv::Mat hem_to_png(const cv::Mat& hem_m) {
  cv::Mat out(hem_m.size(), CV_16U);
  for (int y = 0; y < hem_m.rows; ++y) {
    const float* h = hem_m.ptr<float>(y);
    auto* o = out.ptr<uint16_t>(y);
    for (int x = 0; x < hem_m.cols; ++x)
      o[x] = h[x] < 0 ? kNoTowel : static_cast<uint16_t>(std::min(65534.0f, std::round(h[x] * 1000.0f)));
  }
  return out;
}

cv::Mat hem_from_png(const cv::Mat& png) {
  cv::Mat out(png.size(), CV_32F);
  for (int y = 0; y < png.rows; ++y) {
    const auto* p = png.ptr<uint16_t>(y);
    float* o = out.ptr<float>(y);
    for (int x = 0; x < png.cols; ++x) o[x] = p[x] == kNoTowel ? -1.0f : p[x] / 1000.0f;
  }
  return out;
}

Status write_truth(const std::string& path, const std::vector<FrameTruth>& frames) {
  cv::FileStorage out;
  try {
    if (!out.open(path, cv::FileStorage::WRITE)) return Status::error(path + ": cannot be written");
  } catch (const cv::Exception& e) {
    return Status::error(path + ": cannot be written: " + e.msg);
  }
  out << "frames" << "[";
  for (const FrameTruth& f : frames) {
    out << "{" << "index" << f.index << "rotation_deg" << f.rotation_deg << "corners" << "[";
    for (const CornerLabel& c : f.corners)
      out << "{" << "position" << cv::Vec3d(c.position.x, c.position.y, c.position.z) << "left"
          << cv::Vec2f(c.left.x, c.left.y) << "right" << cv::Vec2f(c.right.x, c.right.y) << "visible"
          << static_cast<int>(c.visible) << "held" << static_cast<int>(c.held) << "}";
    out << "]" << "}";
  }
  out << "]";
  return Status::ok();
}

Status read_truth(const std::string& path, std::vector<FrameTruth>& frames) {
  cv::FileStorage in;
  try {
    if (!in.open(path, cv::FileStorage::READ)) return Status::error(path + ": cannot be opened");
  } catch (const cv::Exception& e) {
    return Status::error(path + ": not a ground-truth file: " + e.msg);
  }
  const cv::FileNode list = in["frames"];
  if (!list.isSeq()) return Status::error(path + ": expected 'frames:' with a list");
  frames.clear();
  for (const cv::FileNode& node : list) {
    FrameTruth f;
    node["index"] >> f.index;
    node["rotation_deg"] >> f.rotation_deg;
    const cv::FileNode corners = node["corners"];
    if (!corners.isSeq())
      return Status::error(path + ": frame " + std::to_string(f.index) + " has no 'corners' list");
    for (const cv::FileNode& c : corners) {
      CornerLabel label;
      cv::Vec3d position;
      cv::Vec2f left, right;
      int visible = 0, held = 0;
      c["position"] >> position;
      c["left"] >> left;
      c["right"] >> right;
      c["visible"] >> visible;
      c["held"] >> held;
      label.position = {position[0], position[1], position[2]};
      label.left = {left[0], left[1]};
      label.right = {right[0], right[1]};
      label.visible = visible != 0;
      label.held = held != 0;
      f.corners.push_back(label);
    }
    frames.push_back(std::move(f));
  }
  return Status::ok();
}

Status write_dataset_index(const std::string& path, const std::vector<SequenceEntry>& sequences) {
  cv::FileStorage out;
  if (!out.open(path, cv::FileStorage::WRITE)) return Status::error(path + ": cannot be written");
  out << "sequences" << "[";
  for (const SequenceEntry& s : sequences)
    out << "{" << "dir" << s.dir << "grip" << s.grip << "towel" << s.towel << "trial" << s.trial << "}";
  out << "]";
  return Status::ok();
}

Status read_dataset_index(const std::string& path, std::vector<SequenceEntry>& sequences) {
  cv::FileStorage in;
  try {
    if (!in.open(path, cv::FileStorage::READ)) return Status::error(path + ": no data set index (dataset.yml)");
  } catch (const cv::Exception& e) {
    return Status::error(path + ": not a data set index: " + e.msg);
  }
  const cv::FileNode list = in["sequences"];
  if (!list.isSeq() || list.size() == 0) return Status::error(path + ": expected 'sequences:' with a list");
  sequences.clear();
  for (const cv::FileNode& node : list) {
    SequenceEntry s;
    node["dir"] >> s.dir;
    node["grip"] >> s.grip;
    node["towel"] >> s.towel;
    node["trial"] >> s.trial;
    if (s.dir.empty()) return Status::error(path + ": a sequence has no 'dir'");
    sequences.push_back(s);
  }
  return Status::ok();
}

}  // namespace graspflow::eval
