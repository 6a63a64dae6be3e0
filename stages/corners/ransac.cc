#include "stages/corners/ransac.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "engine/registry.h"
#include "stages/paper_scale.h"
#include "stages/payload/image.h"

namespace graspflow::vision {

float Corner2D::angle_deg() const {
  const float c = std::clamp(ray_a.dot(ray_b), -1.0f, 1.0f);
  return std::acos(c) * 180.0f / static_cast<float>(CV_PI);
}

namespace {

struct Candidate {
  Corner2D corner;
  std::vector<int> inliers;  // indices of the points on either side, within the side lengths
};

bool crossing(cv::Point2f p, cv::Point2f dp, cv::Point2f q, cv::Point2f dq, cv::Point2f& x) {
  const float det = dp.x * (-dq.y) - dp.y * (-dq.x);
  if (std::abs(det) < 1e-6f) return false;
  const cv::Point2f d = q - p;
  const float s = (d.x * (-dq.y) - d.y * (-dq.x)) / det;
  x = p + dp * s;
  return true;
}

/// Length of a side: from the tip along sorted projections until the summed gaps reach l_gap.
float side_length(std::vector<std::pair<float, int>>& along, float l_gap, std::vector<int>& used) {
  std::sort(along.begin(), along.end());
  float gaps = 0, length = 0, previous = 0;
  for (const auto& [t, index] : along) {
    // Boundary points of a rasterised line lie up to sqrt(2) px apart along it: a spacing of
    // up to 2 px leaves no gap.
    const float gap = std::max(0.0f, t - previous - 2.0f);
    if (gaps + gap >= l_gap) break;
    gaps += gap;
    length = t;
    previous = t;
    used.push_back(index);
  }
  return length;
}

/// Inliers, side lengths and size of the corner at `tip` with rays `a`, `b`.
Candidate measure(const std::vector<EdgePoint>& pts, const std::vector<char>& taken, cv::Point2f tip,
                  cv::Point2f a, cv::Point2f b, const CornerSearch& s) {
  std::vector<std::pair<float, int>> on_a, on_b;
  for (int i = 0; i < static_cast<int>(pts.size()); ++i) {
    if (taken[i]) continue;
    const cv::Point2f d = pts[i].position - tip;
    const float ta = d.dot(a), tb = d.dot(b);
    const float da = ta >= 0 ? std::abs(d.x * a.y - d.y * a.x) : 1e9f;
    const float db = tb >= 0 ? std::abs(d.x * b.y - d.y * b.x) : 1e9f;
    if (da <= s.d_inlier_px && da <= db) on_a.emplace_back(ta, i);
    else if (db <= s.d_inlier_px) on_b.emplace_back(tb, i);
  }
  Candidate c;
  c.corner.tip = tip;
  c.corner.ray_a = a;
  c.corner.ray_b = b;
  c.corner.side_a = side_length(on_a, static_cast<float>(s.l_gap_px), c.inliers);
  c.corner.side_b = side_length(on_b, static_cast<float>(s.l_gap_px), c.inliers);
  c.corner.size = std::min(c.corner.side_a, c.corner.side_b);
  c.corner.inliers = static_cast<int>(c.inliers.size());
  return c;
}

/// Least-squares refit of both sides to their inliers, then measured again.
Candidate refine(const std::vector<EdgePoint>& pts, const std::vector<char>& taken, const Candidate& c,
                 const CornerSearch& s) {
  std::vector<cv::Point2f> side[2];
  for (int i : c.inliers) {
    const cv::Point2f d = pts[i].position - c.corner.tip;
    const float da = std::abs(d.x * c.corner.ray_a.y - d.y * c.corner.ray_a.x);
    const float db = std::abs(d.x * c.corner.ray_b.y - d.y * c.corner.ray_b.x);
    side[da <= db ? 0 : 1].push_back(pts[i].position);
  }
  if (side[0].size() < 2 || side[1].size() < 2) return c;
  cv::Vec4f line[2];
  for (int k = 0; k < 2; ++k) cv::fitLine(side[k], line[k], cv::DIST_HUBER, 0, 0.01, 0.01);
  cv::Point2f tip;
  const cv::Point2f pa(line[0][2], line[0][3]), da(line[0][0], line[0][1]);
  const cv::Point2f pb(line[1][2], line[1][3]), db(line[1][0], line[1][1]);
  if (!crossing(pa, da, pb, db, tip)) return c;
  // Orient each direction from the tip towards its side's points.
  const auto towards = [&](cv::Point2f dir, const std::vector<cv::Point2f>& on) {
    cv::Point2f mean(0, 0);
    for (const auto& p : on) mean += p;
    mean *= 1.0f / static_cast<float>(on.size());
    return (mean - tip).dot(dir) >= 0 ? dir : -dir;
  };
  Candidate refined = measure(pts, taken, tip, towards(da, side[0]), towards(db, side[1]), s);
  return refined.corner.size >= c.corner.size * 0.9f ? refined : c;
}

}  // namespace

Corners2D fit_corners(const std::vector<EdgePoint>& pts, const CornerSearch& s, uint64_t seed) {
  Corners2D found;
  std::vector<char> taken(pts.size(), 0);
  std::mt19937_64 rng(seed);
  const float cos_min = std::cos(static_cast<float>(s.angle_max_deg * CV_PI / 180));
  const float cos_max = std::cos(static_cast<float>(s.angle_min_deg * CV_PI / 180));
  // A tip outside the image is extrapolated from sides that run out of the picture: the corner
  // itself is not seen, so it is no candidate (and the stereo check could not look at it).
  const auto seen = [&](cv::Point2f tip) {
    return s.image.empty() || (tip.x >= 0 && tip.y >= 0 && tip.x < s.image.width && tip.y < s.image.height);
  };
  while (static_cast<int>(found.size()) < s.max_corners) {
    std::vector<int> free;
    for (int i = 0; i < static_cast<int>(pts.size()); ++i)
      if (!taken[i]) free.push_back(i);
    if (free.size() < 2) break;
    std::uniform_int_distribution<size_t> pick(0, free.size() - 1);
    Candidate best;
    best.corner.size = -1;
    for (int it = 0; it < s.iterations; ++it) {
      const EdgePoint& p = pts[free[pick(rng)]];
      const EdgePoint& q = pts[free[pick(rng)]];
      // Compatible: each on the inside of the other's line.
      if ((q.position - p.position).dot(p.inward) <= 0 || (p.position - q.position).dot(q.inward) <= 0) continue;
      cv::Point2f tip;
      if (!crossing(p.position, p.direction, q.position, q.direction, tip)) continue;
      cv::Point2f a = p.position - tip, b = q.position - tip;
      const float la = std::hypot(a.x, a.y), lb = std::hypot(b.x, b.y);
      if (la < 1 || lb < 1) continue;
      a *= 1.0f / la;
      b *= 1.0f / lb;
      const float cos_angle = a.dot(b);
      if (cos_angle < cos_min || cos_angle > cos_max) continue;
      Candidate c = measure(pts, taken, tip, a, b, s);
      if (c.corner.size >= s.l_min_px && c.corner.size > best.corner.size && seen(c.corner.tip)) best = std::move(c);
    }
    if (best.corner.size < s.l_min_px) break;
    best = refine(pts, taken, best, s);
    for (int i : best.inliers) taken[i] = 1;
    if (seen(best.corner.tip)) found.push_back(best.corner);
  }
  std::sort(found.begin(), found.end(), [](const Corner2D& x, const Corner2D& y) { return x.size > y.size; });
  return found;
}

Contract RansacCorners::contract() {
  Contract c(kType, "Corners fitted to the border points by RANSAC");
  c.implements("source 000, section III-C and footnote 7");
  c.input<BorderMap>("border", "the border points B_t with their directions");
  c.optional_input<Image>("image", "the image, only to draw the corners on for debug_dir");
  c.optional_input<FrameInfo>("info", "where the gripper holds the cloth, for grip_radius_px");
  c.output<Corners2D>("corners", "the corners found, largest first; nothing when there is none");
  c.settings<Settings>();
  DebugImages::declare(c);
  return c;
}

void CornerSearch::declare(SettingList<CornerSearch>& s) {
  s.add(&CornerSearch::d_inlier_px, "d_inlier_px", "px at 3312x4416", "inlier distance from a ray").range(0.5, 1000);
  s.add(&CornerSearch::l_gap_px, "l_gap_px", "px at 3312x4416", "summed gaps that end a side").range(1, 5000);
  s.add(&CornerSearch::l_min_px, "l_min_px", "px at 3312x4416", "smallest corner size kept").range(1, 20000);
  s.add(&CornerSearch::angle_min_deg, "angle_min_deg", "deg", "smallest corner angle").range(1, 179);
  s.add(&CornerSearch::angle_max_deg, "angle_max_deg", "deg", "largest corner angle").range(1, 179);
  s.add(&CornerSearch::iterations, "iterations", "", "RANSAC samples per corner").range(1, 1000000);
  s.add(&CornerSearch::max_corners, "max_corners", "", "corners at most, with disjoint inliers").range(1, 64);
  s.rule([](const CornerSearch& c) {
    return c.angle_min_deg < c.angle_max_deg ? Status::ok() : Status::error("angle_min_deg must be below angle_max_deg");
  });
}

void RansacCorners::Settings::declare(SettingList<Settings>& s) {
  s.include(&Settings::search);
  s.add(&Settings::seed, "seed", "", "seed of the sampling; with the frame number, fixes every run").at_least(0);
  s.add(&Settings::grip_radius_px, "grip_radius_px", "px at 3312x4416",
        "drop corners whose tip is this close to where the gripper holds the cloth (the `info` input); 0: keep them")
      .range(0, 20000);
}

CornerSearch RansacCorners::Settings::search_at(cv::Size image) const {
  CornerSearch s = search;
  const double scale = paper_scale(image);
  s.d_inlier_px *= scale;
  s.l_gap_px *= scale;
  s.l_min_px *= scale;
  s.image = image;
  return s;
}

double RansacCorners::Settings::grip_radius_at(cv::Size image) const { return paper_pixels(grip_radius_px, image); }

Status RansacCorners::open(const Params& p) {
  settings_ = read_settings<Settings>(p);
  return debug_.open(p);
}

Status RansacCorners::process(FrameContext& frame) {
  const BorderMap& border = frame.in<BorderMap>("border");
  const cv::Size size = border.score.size();
  Corners2D corners = fit_corners(border.points, settings_.search_at(size), settings_.sample_seed(frame.seq()));
  // Where the gripper holds the cloth, the outline's kinks are the cloth draped over the fingers
  // (or the fingers themselves), and a corner there could not be grasped anyway.
  if (const FrameInfo* info = frame.in_optional<FrameInfo>("info"); info && settings_.grip_radius_px > 0) {
    const double r = settings_.grip_radius_at(size);
    std::erase_if(corners, [&](const Corner2D& c) { return info->near_grip(c.tip, r); });
  }
  if (debug_.enabled()) {
    const Image* image = frame.in_optional<Image>("image");
    cv::Mat picture = image ? image->bgr.clone() : DebugImages::heat_map(border.score, 8.0f);
    for (const EdgePoint& e : border.points) cv::circle(picture, e.position, 1, cv::Scalar(255, 255, 0), -1);
    for (const Corner2D& c : corners) {
      cv::line(picture, c.tip, c.tip + c.ray_a * c.side_a, cv::Scalar(0, 0, 255), 3);
      cv::line(picture, c.tip, c.tip + c.ray_b * c.side_b, cv::Scalar(0, 0, 255), 3);
      cv::circle(picture, c.tip, 8, cv::Scalar(0, 255, 255), 3);
    }
    debug_.png("corners", frame.seq(), picture);
  }
  if (!corners.empty()) frame.out("corners", std::move(corners));
  return Status::ok();
}

}  // namespace graspflow::vision

GRASPFLOW_REGISTER_STAGE(graspflow::vision::RansacCorners)
