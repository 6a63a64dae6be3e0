#include "stages/segment/chroma_key.h"

#include <algorithm>
#include <filesystem>
#include <numeric>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "engine/registry.h"
#include "stages/opencv_threads.h"
#include "stages/paper_scale.h"
#include "stages/payload/image.h"

namespace graspflow::vision {

Contract ChromaKeySegment::contract() {
  Contract c("segment.chroma_key", "The foreground against a solid background colour, and its boundary points E_t");
  c.implements("source 000, section III-B (E_t) and section IV (known background colour)");
  c.input<Image>("image", "the camera image");
  c.output<Foreground>("foreground", "mask, bounding box and boundary points; nothing when no foreground is found");
  c.settings<Settings>();
  DebugImages::declare(c);
  return c;
}

void ChromaKeySegment::Settings::declare(SettingList<Settings>& s) {
  s.add(&Settings::hue_min, "hue_min", "", "background hue, low end (OpenCV hue, 0..180)").range(0, 180);
  s.add(&Settings::hue_max, "hue_max", "", "background hue, high end").range(0, 180);
  s.add(&Settings::sat_min, "sat_min", "", "background saturation at least").range(0, 255);
  s.add(&Settings::val_min, "val_min", "", "background value at least").range(0, 255);
  s.add(&Settings::morph_px, "morph_px", "px at 3312x4416", "opening and closing size that cleans the mask").range(0, 500);
  s.add(&Settings::components, "components", "", "keep this many largest foreground components").range(1, 64);
  s.add(&Settings::smooth_px, "smooth_px", "px at 3312x4416", "Gaussian along the contour for sub-pixel edges").range(0.5, 200);
  s.add(&Settings::mask_dir, "mask_dir", "", "read masks (same file names as the images) instead of keying");
}

Status ChromaKeySegment::open(const Params& p) {
  settings_ = read_settings<Settings>(p);
  use_engine_threads_only();
  if (settings_.hue_min > settings_.hue_max) return Status::error("hue_min must not exceed hue_max");
  if (!settings_.mask_dir.empty() && !std::filesystem::is_directory(settings_.mask_dir))
    return Status::error("mask_dir '" + settings_.mask_dir + "': no such folder");
  return debug_.open(p);
}

void ChromaKeySegment::outline(Foreground& fg, double smooth_px) {
  fg.box = cv::boundingRect(fg.mask);
  const double sigma = paper_pixels(smooth_px, fg.mask.size());
  fg.edges = boundary(fg.mask, sigma, static_cast<int>(8 * sigma));
}

std::vector<EdgePoint> ChromaKeySegment::boundary(const cv::Mat& mask, double sigma_px, int min_contour_points) {
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask.clone(), contours, cv::RETR_LIST, cv::CHAIN_APPROX_NONE);
  std::vector<EdgePoint> edges;
  const int half = std::max(1, static_cast<int>(std::ceil(3 * sigma_px)));
  std::vector<double> kernel(2 * half + 1);
  for (int k = -half; k <= half; ++k) kernel[k + half] = std::exp(-0.5 * k * k / (sigma_px * sigma_px));
  const double norm = std::accumulate(kernel.begin(), kernel.end(), 0.0);
  for (const auto& c : contours) {
    const int n = static_cast<int>(c.size());
    if (n < min_contour_points) continue;
    // Circular smoothing of the closed contour: sub-pixel positions.
    std::vector<cv::Point2f> smooth(n);
    for (int i = 0; i < n; ++i) {
      double x = 0, y = 0;
      for (int k = -half; k <= half; ++k) {
        const cv::Point& q = c[((i + k) % n + n) % n];
        x += kernel[k + half] * q.x;
        y += kernel[k + half] * q.y;
      }
      smooth[i] = cv::Point2f(static_cast<float>(x / norm), static_cast<float>(y / norm));
    }
    const int step = std::max(1, static_cast<int>(sigma_px / 2));
    for (int i = 0; i < n; ++i) {
      cv::Point2f t = smooth[(i + step) % n] - smooth[((i - step) % n + n) % n];
      const float len = std::hypot(t.x, t.y);
      if (len < 1e-6f) continue;
      t *= 1.0f / len;
      cv::Point2f normal(-t.y, t.x);
      // The normal that points into the foreground, judged a few pixels away.
      const cv::Point2f probe = smooth[i] + normal * 3.0f;
      const int px = std::clamp(static_cast<int>(std::lround(probe.x)), 0, mask.cols - 1);
      const int py = std::clamp(static_cast<int>(std::lround(probe.y)), 0, mask.rows - 1);
      if (mask.at<uchar>(py, px) == 0) normal = -normal;
      edges.push_back({smooth[i], t, normal});
    }
  }
  return edges;
}

cv::Mat ChromaKeySegment::key(const cv::Mat& bgr, const Settings& s) {
  cv::Mat hsv, background, mask;
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
  cv::inRange(hsv, cv::Scalar(static_cast<double>(s.hue_min), static_cast<double>(s.sat_min), static_cast<double>(s.val_min)),
              cv::Scalar(static_cast<double>(s.hue_max), 255, 255), background);
  cv::bitwise_not(background, mask);
  const int morph = static_cast<int>(std::lround(paper_pixels(s.morph_px, mask.size())));
  if (morph >= 1) {
    const cv::Mat k = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * morph + 1, 2 * morph + 1));
    cv::morphologyEx(mask, mask, cv::MORPH_OPEN, k);
    cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, k);
  }
  return mask;
}

Status ChromaKeySegment::process(FrameContext& frame) {
  const Image& image = frame.in<Image>("image");
  if (image.bgr.empty()) return Status::error("empty image");
  cv::Mat mask;
  if (!settings_.mask_dir.empty()) {
    const auto path = std::filesystem::path(settings_.mask_dir) / std::filesystem::path(image.source).filename();
    mask = cv::imread(path.string(), cv::IMREAD_GRAYSCALE);
    if (mask.empty()) return Status::error(path.string() + ": cannot read the mask");
    if (mask.size() != image.bgr.size()) return Status::error(path.string() + ": the mask's size differs from the image's");
    cv::threshold(mask, mask, 127, 255, cv::THRESH_BINARY);
  } else {
    mask = key(image.bgr, settings_);
  }
  // Keep the largest components only: specks of noise and stray objects go.
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  std::vector<int> order;
  for (int l = 1; l < n; ++l) order.push_back(l);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return stats.at<int>(a, cv::CC_STAT_AREA) > stats.at<int>(b, cv::CC_STAT_AREA);
  });
  if (order.empty()) {  // no foreground: the output carries nothing
    plausibility_.check(frame.seq(), 0, "every pixel has the background's colour");
    return Status::ok();
  }
  std::vector<uchar> keep(n, 0);
  for (int k = 0; k < std::min<int>(settings_.components, static_cast<int>(order.size())); ++k) keep[order[k]] = 255;
  Foreground fg;
  fg.mask = cv::Mat(mask.size(), CV_8U, cv::Scalar(0));
  for (int y = 0; y < mask.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    uchar* m = fg.mask.ptr<uchar>(y);
    for (int x = 0; x < mask.cols; ++x) m[x] = keep[l[x]];
  }
  fg.share = static_cast<double>(cv::countNonZero(fg.mask)) / static_cast<double>(fg.mask.total());
  plausibility_.check(frame.seq(), fg.share);
  outline(fg, settings_.smooth_px);
  debug_.png("mask", frame.seq(), fg.mask);
  frame.out("foreground", std::move(fg));
  return Status::ok();
}

}  // namespace graspflow::vision

GRASPFLOW_REGISTER_STAGE(graspflow::vision::ChromaKeySegment)
