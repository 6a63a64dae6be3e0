#include "stages/segment/depth_cone.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "engine/log.h"
#include "engine/registry.h"
#include "stages/opencv_threads.h"
#include "stages/segment/chroma_key.h"

namespace graspflow::vision {

Contract DepthConeSegment::contract() {
  Contract c("segment.depth_cone", "The held cloth from depth: the points in a cone hanging from the grip");
  c.implements("source 003, section 3.3.1 (the cone from the gripper's tool point)");
  c.optional_input<DepthImage>("depth", "an RGB-D camera's depth (this or points)");
  c.optional_input<PointCloud>("points", "stereo's points (this or depth)");
  c.input<FrameInfo>("info", "the grip's pixel (grips)");
  c.output<Foreground>("foreground", "mask, box, boundary points, share and confidence; nothing when no grip is seen");
  c.settings<Settings>();
  DebugImages::declare(c);  // the cone's mask over the depth
  return c;
}

void DepthConeSegment::Settings::declare(SettingList<Settings>& s) {
  s.add(&Settings::length_m, "length_m", "m", "the cone's length below the grip").range(0.01, 10);
  s.add(&Settings::aperture_deg, "aperture_deg", "deg", "the cone's full opening angle").range(1, 170);
  s.add(&Settings::grip_radius_m, "grip_radius_m", "m", "the cone's radius at the grip").range(0, 2);
  s.add(&Settings::above_m, "above_m", "m", "how far above the grip the cloth may reach").range(0, 2);
  s.add(&Settings::behind_m, "behind_m", "m", "points further than this behind the grip are background").range(0, 10);
  s.add(&Settings::front_m, "front_m", "m", "points nearer than this in front of the grip are not the cloth").range(0, 10);
  s.add(&Settings::down, "down", "", "the robot's vertical in the camera's frame, \"x,y,z\"");
  s.add(&Settings::grip_window_px, "grip_window_px", "px", "readings around the grip's pixel that place it in 3-D")
      .range(1, 500);
  s.add(&Settings::morph_px, "morph_px", "px", "the closing that fills the sensor's holes").range(0, 100);
  s.rule([](const Settings& settings) { return settings.down_vector().status(); });
}

Result<cv::Vec3f> parse_direction(const std::string& text, const std::string& name) {
  std::istringstream in(text);
  cv::Vec3f v;
  char comma1 = 0, comma2 = 0;
  if (!(in >> v[0] >> comma1 >> v[1] >> comma2 >> v[2]) || comma1 != ',' || comma2 != ',' || !(in >> std::ws).eof())
    return Status::error("parameter '" + name + "': '" + text + "' is not three numbers \"x,y,z\"");
  const double n = cv::norm(v);
  if (!(n > 1e-6)) return Status::error("parameter '" + name + "': '" + text + "' has no direction");
  return cv::Vec3f(v * static_cast<float>(1.0 / n));
}

Result<cv::Vec3f> DepthConeSegment::Settings::down_vector() const { return parse_direction(down, "down"); }

Status DepthConeSegment::open(const Params& p) {
  settings_ = read_settings<Settings>(p);
  if (Status s = debug_.open(p); !s.is_ok()) return s;
  use_engine_threads_only();
  auto down = settings_.down_vector();
  if (!down) return down.status();
  down_ = *down;
  return Status::ok();
}

cv::Mat DepthConeSegment::points_of(const DepthImage& depth) {
  cv::Mat xyz(depth.metres.size(), CV_32FC3);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int y = 0; y < xyz.rows; ++y) {
    cv::Vec3f* out = xyz.ptr<cv::Vec3f>(y);
    for (int x = 0; x < xyz.cols; ++x) out[x] = depth.has(x, y) ? depth.point(x, y) : cv::Vec3f(nan, nan, nan);
  }
  return xyz;
}

cv::Mat DepthConeSegment::segment(const cv::Mat& xyz, cv::Point2f grip, const Settings& s, cv::Vec3f down,
                                  double* confidence) {
  if (confidence) *confidence = 0;
  // The grip in 3-D, from the readings near its pixel: the nearest of them are the fingers and
  // the cloth they hold (the wall behind shows around them), so the median of those within
  // 10 cm of the nearest fifth.
  const int w = static_cast<int>(s.grip_window_px);
  const cv::Rect window = cv::Rect(static_cast<int>(grip.x) - w, static_cast<int>(grip.y) - w, 2 * w + 1, 2 * w + 1) &
                          cv::Rect(0, 0, xyz.cols, xyz.rows);
  std::vector<cv::Vec3f> near;
  for (int y = window.y; y < window.y + window.height; ++y)
    for (int x = window.x; x < window.x + window.width; ++x)
      if (const cv::Vec3f& q = xyz.at<cv::Vec3f>(y, x); std::isfinite(q[2])) near.push_back(q);
  if (near.empty()) return cv::Mat();
  std::sort(near.begin(), near.end(), [](const cv::Vec3f& a, const cv::Vec3f& b) { return a[2] < b[2]; });
  const float limit = near[near.size() / 5][2] + 0.1f;
  std::vector<float> gx, gy, gz;
  for (const cv::Vec3f& q : near)
    if (q[2] <= limit) {
      gx.push_back(q[0]);
      gy.push_back(q[1]);
      gz.push_back(q[2]);
    }
  auto median = [](std::vector<float>& v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  const cv::Vec3f p(median(gx), median(gy), median(gz));

  const float tan_half = static_cast<float>(std::tan(s.aperture_deg * CV_PI / 360));
  cv::Mat mask(xyz.size(), CV_8U, cv::Scalar(0));
  for (int y = 0; y < xyz.rows; ++y) {
    const cv::Vec3f* row = xyz.ptr<cv::Vec3f>(y);
    uchar* m = mask.ptr<uchar>(y);
    for (int x = 0; x < xyz.cols; ++x) {
      const cv::Vec3f& q = row[x];
      if (!std::isfinite(q[2])) continue;
      if (q[2] - p[2] > s.behind_m || p[2] - q[2] > s.front_m) continue;
      const cv::Vec3f v = q - p;
      const float t = v.dot(down);
      if (t < -s.above_m || t > s.length_m) continue;
      const cv::Vec3f off_axis = v - t * down;
      if (cv::norm(off_axis) <= s.grip_radius_m + std::max(0.f, t) * tan_half) m[x] = 255;
    }
  }
  const cv::Mat read = mask.clone();
  if (s.morph_px > 0) {
    const int k = static_cast<int>(2 * s.morph_px + 1);
    cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(k, k)));
  }
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  int best = 0;
  for (int l = 1; l < n; ++l)
    if (best == 0 || stats.at<int>(l, cv::CC_STAT_AREA) > stats.at<int>(best, cv::CC_STAT_AREA)) best = l;
  if (best == 0) return cv::Mat(xyz.size(), CV_8U, cv::Scalar(0));
  mask = labels == best;
  if (confidence)
    *confidence = static_cast<double>(cv::countNonZero(read & mask)) / std::max(1, cv::countNonZero(mask));
  return mask;
}

Status DepthConeSegment::process(FrameContext& frame) {
  const FrameInfo& info = frame.in<FrameInfo>("info");
  const DepthImage* depth = frame.in_optional<DepthImage>("depth");
  const PointCloud* points = frame.in_optional<PointCloud>("points");
  if (!depth && !points) return Status::ok();  // no depth on this frame: nothing to say
  if (info.grips.empty()) return Status::ok();  // nothing held in view
  const cv::Mat xyz = depth ? points_of(*depth) : points->xyz;
  Foreground fg;
  fg.mask = segment(xyz, info.grips.front(), settings_, down_, &fg.confidence);
  if (fg.mask.empty()) {
    if (!said_no_grip_reading_.exchange(true))
      log_note("segment.depth_cone: frame " + std::to_string(frame.seq()) + ": no depth reading within " +
               std::to_string(settings_.grip_window_px) + " px of the grip, so no cone (said once)");
    return Status::ok();
  }
  const int area = cv::countNonZero(fg.mask);
  fg.share = static_cast<double>(area) / static_cast<double>(fg.mask.total());
  plausibility_.check(frame.seq(), fg.share, "no reading inside the cone");
  if (area == 0) return Status::ok();
  ChromaKeySegment::outline(fg, ChromaKeySegment::Settings{}.smooth_px);
  if (debug_.enabled() && depth) {
    // The depth as a heat map (nearest hot), the cloth inside the cone bright, the rest dimmed.
    cv::Mat dim = DebugImages::depth_in_mask(depth->metres, fg.mask);
    cv::circle(dim, info.grips.front(), 8, {255, 255, 255}, 2);
    debug_.png("cone", frame.seq(), dim);
  }
  frame.out("foreground", std::move(fg));
  return Status::ok();
}

}  // namespace graspflow::vision

GRASPFLOW_REGISTER_STAGE(graspflow::vision::DepthConeSegment)
