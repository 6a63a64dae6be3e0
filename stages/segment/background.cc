#include "stages/segment/background.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "engine/registry.h"
#include "stages/opencv_threads.h"
#include "stages/segment/chroma_key.h"

namespace graspflow::vision {

Contract BackgroundSegment::contract() {
  Contract c("segment.background",
             "The held cloth against a real room, by colour: a background learned from frames without a grip");
  c.implements("source 003, section 3.3.1 (the cone below the grip), in colour instead of depth");
  c.input<Image>("image", "the camera image");
  c.input<FrameInfo>("info", "where the robot holds the cloth (grips); frames without one teach the background");
  c.output<Foreground>("foreground", "mask, box, boundary points, share and confidence; nothing while learning");
  c.settings<Settings>();
  DebugImages::declare(c);
  c.serial();  // it learns from the frames in order
  return c;
}

void BackgroundSegment::Settings::declare(SettingList<Settings>& s) {
  s.add(&Settings::background, "background", "", "an image of the empty scene; empty: learn it from frames without a grip");
  s.add(&Settings::learn_frames, "learn_frames", "frames", "frames the learned background is the median of").range(1, 200);
  s.add(&Settings::learn_every, "learn_every", "frames", "take one frame without a grip in this many").range(1, 10000);
  s.add(&Settings::threshold, "threshold", "", "the Lab difference |dL| + 2|da| + 2|db| that makes a pixel foreground")
      .range(1, 1000);
  s.add(&Settings::cone_deg, "cone_deg", "deg", "the half angle of the cone below the grip").range(1, 80);
  s.add(&Settings::grip_radius_px, "grip_radius_px", "px", "the cone's half width at the grip").range(0, 2000);
  s.add(&Settings::region_px, "region_px", "px", "the segmented region reaches this far below the grip").range(10, 20000);
  s.add(&Settings::scale, "scale", "", "segment at this scale of the image").range(0.1, 1);
}

Status BackgroundSegment::open(const Params& p) {
  settings_ = read_settings<Settings>(p);
  use_engine_threads_only();
  if (!settings_.background.empty()) {
    background_ = cv::imread(settings_.background, cv::IMREAD_COLOR);
    if (background_.empty()) return Status::error("background '" + settings_.background + "': cannot read it as an image");
  }
  return debug_.open(p);
}

Status BackgroundSegment::learn(const Image& image) {
  if (frames_without_grip_++ % static_cast<uint64_t>(settings_.learn_every) != 0) return Status::ok();
  if (!samples_.empty() && samples_.front().size() != image.bgr.size())
    return Status::error("the image size changed while learning the background");
  samples_.push_back(image.bgr.clone());
  if (samples_.size() < static_cast<size_t>(settings_.learn_frames)) return Status::ok();
  // The per-pixel median: an arm or the cloth passing through some samples does not stay.
  const int n = static_cast<int>(samples_.size());
  background_.create(samples_.front().size(), CV_8UC3);
  std::vector<uchar> values(n);
  for (int y = 0; y < background_.rows; ++y) {
    std::vector<const uchar*> rows(n);
    for (int k = 0; k < n; ++k) rows[k] = samples_[k].ptr<uchar>(y);
    uchar* out = background_.ptr<uchar>(y);
    for (int i = 0; i < background_.cols * 3; ++i) {
      for (int k = 0; k < n; ++k) values[k] = rows[k][i];
      std::nth_element(values.begin(), values.begin() + n / 2, values.end());
      out[i] = values[n / 2];
    }
  }
  samples_.clear();
  samples_.shrink_to_fit();
  return Status::ok();
}

cv::Mat BackgroundSegment::segment(const cv::Mat& image, const cv::Mat& background, cv::Point2f grip,
                                   const Settings& s, double* confidence) {
  cv::Mat mask(image.size(), CV_8U, cv::Scalar(0));
  if (confidence) *confidence = 0;
  const double tan_cone = std::tan(s.cone_deg * CV_PI / 180);
  const double reach = static_cast<double>(s.region_px);
  const double half_width = s.grip_radius_px + reach * tan_cone;
  const double above = s.grip_radius_px / 4;  // the cloth wraps over the fingers a little
  cv::Rect roi(static_cast<int>(std::floor(grip.x - half_width)), static_cast<int>(std::floor(grip.y - above)),
               static_cast<int>(std::ceil(2 * half_width)), static_cast<int>(std::ceil(reach + above)));
  roi &= cv::Rect(0, 0, image.cols, image.rows);
  if (roi.width < 4 || roi.height < 4) return mask;

  // The difference in Lab at the working scale, blurred a little against the sensor's noise.
  const double k = s.scale;
  cv::Mat a, b;
  cv::resize(image(roi), a, cv::Size(), k, k, cv::INTER_AREA);
  cv::resize(background(roi), b, a.size(), 0, 0, cv::INTER_AREA);
  cv::cvtColor(a, a, cv::COLOR_BGR2Lab);
  cv::cvtColor(b, b, cv::COLOR_BGR2Lab);
  cv::GaussianBlur(a, a, cv::Size(5, 5), 0);
  cv::GaussianBlur(b, b, cv::Size(5, 5), 0);
  cv::Mat d;
  cv::absdiff(a, b, d);
  cv::Mat diff(a.size(), CV_16U);
  for (int y = 0; y < d.rows; ++y) {
    const cv::Vec3b* p = d.ptr<cv::Vec3b>(y);
    uint16_t* q = diff.ptr<uint16_t>(y);
    for (int x = 0; x < d.cols; ++x) q[x] = static_cast<uint16_t>(p[x][0] + 2 * p[x][1] + 2 * p[x][2]);
  }

  // Foreground inside the cone below the grip.
  cv::Mat small(a.size(), CV_8U, cv::Scalar(0));
  const double apex_x = (grip.x - roi.x) * k, apex_y = (grip.y - above - roi.y) * k;
  const double radius = s.grip_radius_px * k;
  const auto threshold = static_cast<uint16_t>(std::lround(s.threshold));
  for (int y = 0; y < small.rows; ++y) {
    const double dy = y - apex_y;
    if (dy < 0) continue;
    const double w = dy * tan_cone + radius;
    const uint16_t* q = diff.ptr<uint16_t>(y);
    uchar* m = small.ptr<uchar>(y);
    for (int x = std::max(0, static_cast<int>(std::ceil(apex_x - w))); x <= std::min(small.cols - 1.0, apex_x + w); ++x)
      if (q[x] > threshold) m[x] = 255;
  }
  cv::morphologyEx(small, small, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(5, 5)));
  cv::morphologyEx(small, small, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(9, 9)));

  // The largest part, its holes filled (the cloth's pattern can match the wall in places).
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(small, labels, stats, centroids, 8, CV_32S);
  int best = 0;
  for (int l = 1; l < n; ++l)
    if (best == 0 || stats.at<int>(l, cv::CC_STAT_AREA) > stats.at<int>(best, cv::CC_STAT_AREA)) best = l;
  if (best == 0) return mask;
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(labels == best, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  small.setTo(0);
  cv::drawContours(small, contours, -1, cv::Scalar(255), cv::FILLED);

  if (confidence) {
    const cv::Mat clear = (diff > 2 * threshold) & small;
    *confidence = static_cast<double>(cv::countNonZero(clear)) / std::max(1, cv::countNonZero(small));
  }
  // Back to full resolution; the blur and the closing grow the mask by about a pixel there.
  cv::Mat up;
  cv::resize(small, up, roi.size(), 0, 0, cv::INTER_LINEAR);
  up = up > 127;
  cv::erode(up, up, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(3, 3)));
  up.copyTo(mask(roi));
  return mask;
}

Status BackgroundSegment::process(FrameContext& frame) {
  const Image& image = frame.in<Image>("image");
  const FrameInfo& info = frame.in<FrameInfo>("info");
  if (image.bgr.empty()) return Status::error("empty image");
  if (info.grips.empty()) return background_.empty() ? learn(image) : Status::ok();
  if (background_.empty())
    return Status::error("a grip on frame " + std::to_string(info.index) + " before the background was learned: " +
                         std::to_string(samples_.size()) + " of " + std::to_string(settings_.learn_frames) +
                         " frames without a grip seen (start the video earlier, lower learn_frames, or give background)");
  if (background_.size() != image.bgr.size())
    return Status::error("the background is " + std::to_string(background_.cols) + "x" + std::to_string(background_.rows) +
                         ", the image " + std::to_string(image.bgr.cols) + "x" + std::to_string(image.bgr.rows));
  ++segmented_;
  Foreground fg;
  fg.mask = segment(image.bgr, background_, info.grips.front(), settings_, &fg.confidence);
  const int area = cv::countNonZero(fg.mask);
  fg.share = static_cast<double>(area) / (static_cast<double>(fg.mask.total()));
  plausibility_.check(frame.seq(), fg.share, "nothing below the grip differs from the background");
  debug_.png("mask", frame.seq(), fg.mask);
  if (debug_.enabled() && area > 0) {
    // The mask's outline over the image, cut to the mask's surroundings: a full frame per
    // picture would be megabytes, and the cloth is a small part of it.
    cv::Mat overlay = image.bgr.clone();
    std::vector<std::vector<cv::Point>> outline;
    cv::findContours(fg.mask.clone(), outline, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
    cv::drawContours(overlay, outline, -1, cv::Scalar(0, 255, 0), 2);
    cv::circle(overlay, info.grips.front(), 6, cv::Scalar(0, 0, 255), cv::FILLED);
    const cv::Rect around = (cv::boundingRect(fg.mask) + cv::Size(160, 160) - cv::Point(80, 80)) &
                            cv::Rect(0, 0, overlay.cols, overlay.rows);
    debug_.png("overlay", frame.seq(), overlay(around));
  }
  if (area == 0) return Status::ok();
  // E_t as the chroma key gives it (its default smoothing), so the border and corner stages run after either.
  ChromaKeySegment::outline(fg, ChromaKeySegment::Settings{}.smooth_px);
  frame.out("foreground", std::move(fg));
  return Status::ok();
}

std::string BackgroundSegment::report() const {
  std::string out = background_.empty() ? "the background was never learned (" + std::to_string(samples_.size()) +
                                              " of " + std::to_string(settings_.learn_frames) + " frames without a grip)"
                                        : "segmented " + std::to_string(segmented_) + " frames with a grip";
  const std::string pictures = debug_.report();
  return pictures.empty() ? out : out + "; " + pictures;
}

}  // namespace graspflow::vision

GRASPFLOW_REGISTER_STAGE(graspflow::vision::BackgroundSegment)
