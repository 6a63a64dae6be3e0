#include "stages/debug_images.h"

#include <cstdio>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

namespace graspflow::vision {

void DebugImages::Settings::declare(SettingList<Settings>& s) {
  s.add(&Settings::debug_dir, "debug_dir", "", "write what the stage produced into this folder, one file per frame; empty: off");
}

Status DebugImages::open(const Params& params) {
  dir_ = read_settings<Settings>(params).debug_dir;
  if (dir_.empty()) return Status::ok();
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  if (ec) return Status::error("cannot create debug_dir '" + dir_ + "': " + ec.message());
  // OpenCV fills its table of image codecs on first use, unguarded: two workers' first
  // imwrite raced on it (ThreadSanitizer, as in graspflow synth). open() runs before the
  // workers start, so fill it here.
  if (!cv::haveImageWriter(".png")) return Status::error("this OpenCV cannot write .png files for debug_dir");
  return Status::ok();
}

std::string DebugImages::path(const std::string& what, uint64_t seq, const char* extension) const {
  char name[64];
  std::snprintf(name, sizeof name, "_%06llu.%s", static_cast<unsigned long long>(seq), extension);
  return (std::filesystem::path(dir_) / (what + name)).string();
}

void DebugImages::png(const std::string& what, uint64_t seq, const cv::Mat& image) const {
  if (enabled() && cv::imwrite(path(what, seq, "png"), image)) ++written_;
}

void DebugImages::flo(const std::string& what, uint64_t seq, const cv::Mat& flow) const {
  if (enabled() && cv::writeOpticalFlow(path(what, seq, "flo"), flow)) ++written_;
}

std::string DebugImages::report() const {
  if (!enabled()) return {};
  return "wrote " + std::to_string(written_.load()) + " files to " + dir_ + "/";
}

cv::Mat DebugImages::flow_colour(const cv::Mat& flow, float max_magnitude) {
  // The Middlebury convention: hue is the direction, saturation the magnitude.
  std::vector<cv::Mat> uv(2);
  cv::split(flow, uv);
  cv::Mat magnitude, angle;
  cv::cartToPolar(uv[0], uv[1], magnitude, angle, true);
  cv::patchNaNs(magnitude, 0);
  cv::patchNaNs(angle, 0);
  if (max_magnitude <= 0) {
    double hi = 0;
    cv::minMaxLoc(magnitude, nullptr, &hi);
    max_magnitude = std::max(1.0f, static_cast<float>(hi));
  }
  cv::Mat hsv[3] = {angle * 0.5, cv::min(magnitude * (255.0 / max_magnitude), 255.0), cv::Mat(flow.size(), CV_32F, 255.0)};
  cv::Mat merged, bgr;
  cv::merge(hsv, 3, merged);
  merged.convertTo(merged, CV_8UC3);
  cv::cvtColor(merged, bgr, cv::COLOR_HSV2BGR);
  return bgr;
}

cv::Mat DebugImages::heat_map(const cv::Mat& values, float max_value) {
  cv::Mat scaled, colour;
  values.convertTo(scaled, CV_8U, 255.0 / std::max(max_value, 1e-6f));
  cv::applyColorMap(scaled, colour, cv::COLORMAP_INFERNO);
  return colour;
}

cv::Mat DebugImages::depth_in_mask(const cv::Mat& metres, const cv::Mat& mask) {
  cv::Mat near_first = cv::Mat::zeros(metres.size(), CV_32F);
  cv::subtract(cv::Scalar(3.0), metres, near_first, metres > 0);
  cv::Mat shown = heat_map(near_first, 3.0f);
  cv::Mat dim;
  cv::addWeighted(shown, 0.3, cv::Mat::zeros(shown.size(), shown.type()), 0.7, 0, dim);
  shown.copyTo(dim, mask);
  return dim;
}

}  // namespace graspflow::vision
