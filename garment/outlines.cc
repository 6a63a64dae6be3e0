#include "garment/outlines.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "garment/contour.h"

namespace graspflow::garment {

namespace {

double uniform(std::mt19937_64& rng, double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }

/// A garment's outline before it is drawn: its landmarks, the points the outline passes through
/// between each landmark and the next (a neckline), and how much each landmark is rounded.
struct Sketch {
  std::vector<cv::Point2d> landmarks;
  std::vector<std::vector<cv::Point2d>> via;  ///< per edge m (landmark m to m+1)
  std::vector<double> round_cm;                ///< per landmark
};

/// The sketch drawn as cloth: sampled every 2.5 mm, each landmark's corner cut by a quadratic
/// curve `round_cm` either side, and the whole outline waved along its normal by two sines.
std::vector<cv::Point2d> draw(const Sketch& s, std::mt19937_64& rng) {
  const size_t m = s.landmarks.size();
  const double step = 0.25;
  std::vector<cv::Point2d> out;
  for (size_t e = 0; e < m; ++e) {
    std::vector<cv::Point2d> knots = {s.landmarks[e]};
    knots.insert(knots.end(), s.via[e].begin(), s.via[e].end());
    knots.push_back(s.landmarks[(e + 1) % m]);
    const double r0 = s.round_cm[e], r1 = s.round_cm[(e + 1) % m];
    // The corner at the edge's start: from the point r0 before it on the previous edge to the
    // point r0 after it on this one, bent towards the landmark.
    const cv::Point2d prev_dir = [&] {
      const auto& pv = s.via[(e + m - 1) % m];
      const cv::Point2d before = pv.empty() ? s.landmarks[(e + m - 1) % m] : pv.back();
      const cv::Point2d d = s.landmarks[e] - before;
      return d / cv::norm(d);
    }();
    const cv::Point2d next_dir = (knots[1] - knots[0]) / cv::norm(knots[1] - knots[0]);
    const cv::Point2d a = s.landmarks[e] - prev_dir * r0, b = s.landmarks[e] + next_dir * r0;
    for (double t = 0; t < 1; t += step / std::max(step, 2 * r0))
      out.push_back((1 - t) * (1 - t) * a + 2 * (1 - t) * t * s.landmarks[e] + t * t * b);
    // The edge itself, through its via points, up to r1 before its end.
    for (size_t k = 0; k + 1 < knots.size(); ++k) {
      const cv::Point2d p = knots[k], q = knots[k + 1];
      const double len = cv::norm(q - p);
      const double from = k == 0 ? r0 : 0, to = k + 2 == knots.size() ? len - r1 : len;
      for (double d = from; d < to; d += step) out.push_back(p + (q - p) * (d / len));
    }
  }
  // Waves of a few millimetres, as a garment spread by hand shows along its edges.
  const double amp1 = uniform(rng, 0.05, 0.25), amp2 = uniform(rng, 0.03, 0.12);
  const double len1 = uniform(rng, 15, 40), len2 = uniform(rng, 4, 9);
  const double ph1 = uniform(rng, 0, 2 * CV_PI), ph2 = uniform(rng, 0, 2 * CV_PI);
  std::vector<cv::Point2d> waved(out.size());
  double s_along = 0;
  for (size_t i = 0; i < out.size(); ++i) {
    const cv::Point2d d = out[(i + 1) % out.size()] - out[(i + out.size() - 1) % out.size()];
    const double n = cv::norm(d);
    const cv::Point2d normal = n > 0 ? cv::Point2d(d.y, -d.x) / n : cv::Point2d(0, 0);
    if (i > 0) s_along += cv::norm(out[i] - out[i - 1]);
    const double offset =
        amp1 * std::sin(2 * CV_PI * s_along / len1 + ph1) + amp2 * std::sin(2 * CV_PI * s_along / len2 + ph2);
    waved[i] = out[i] + normal * offset;
  }
  return waved;
}

Sketch towel(std::mt19937_64& rng) {
  const double a = uniform(rng, 32, 78), b = uniform(rng, 32, 48);
  const double w = std::max(a, b), h = std::min(a, b);
  // Source 000 draws a towel's sides as 32-78 and 32-48 cm; which lies across the image is
  // random. The model's "top" edge (top_left to top_right) is a longer side, wherever it lies.
  Sketch s;
  if (std::bernoulli_distribution(0.5)(rng))
    s.landmarks = {{0, 0}, {w, 0}, {w, h}, {0, h}};
  else
    s.landmarks = {{h, 0}, {h, w}, {0, w}, {0, 0}};
  s.via.resize(4);
  for (int i = 0; i < 4; ++i) s.round_cm.push_back(uniform(rng, 0.2, 0.8));
  return s;
}

Sketch trousers(std::mt19937_64& rng) {
  const double waist = uniform(rng, 30, 44), length = uniform(rng, 55, 90);
  // Legs a little apart, as trousers are spread for folding: the slit between them opens at 15 to
  // 45 degrees (laid together, a half-scale mask closes the slit and the crotch is lost).
  const double flare = uniform(rng, 0, 5);
  const double leg = uniform(rng, 0.6, 0.85) * (waist / 2 + flare);  // a leg's width at its end
  const double crotch = uniform(rng, 0.28, 0.4) * length;
  Sketch s;
  s.landmarks = {{0, 0},
                 {waist, 0},
                 {waist + flare, length},
                 {waist + flare - leg, length},
                 {waist / 2, crotch},
                 {-flare + leg, length},
                 {-flare, length}};
  s.via.resize(7);
  s.round_cm = {uniform(rng, 0.2, 0.6), uniform(rng, 0.2, 0.6), uniform(rng, 0.2, 0.6), uniform(rng, 0.2, 0.6),
                uniform(rng, 0.8, 2.0), 0, uniform(rng, 0.2, 0.6)};
  s.round_cm[5] = s.round_cm[3];
  return s;
}

Sketch shirt(std::mt19937_64& rng, bool long_sleeves) {
  const double body = uniform(rng, 38, 56), height = uniform(rng, 50, 75);
  const double drop = uniform(rng, 2, 5);  // the shoulder's slope down to the sleeve
  const double armhole = uniform(rng, 0.28, 0.36) * height;
  const double turn = (long_sleeves ? uniform(rng, 45, 70) : uniform(rng, 25, 50)) * CV_PI / 180;
  const double sleeve = long_sleeves ? uniform(rng, 0.75, 0.95) * height : uniform(rng, 0.22, 0.35) * height;
  const double end = long_sleeves ? uniform(rng, 8, 12) : uniform(rng, 0.38, 0.5) * armhole;
  const double neck = uniform(rng, 0.3, 0.4) * body, neck_depth = uniform(rng, 4, 9);
  // The left half; the right is its mirror image about x = body / 2.
  const cv::Point2d bottom(0, height), armpit(0, drop + armhole), shoulder(0, drop);
  // The sleeve about its own axis, from the middle of the armhole: its end square to the axis,
  // so that its two corners are alike (they share one distribution, source 003 Fig. 13).
  const cv::Point2d along(-std::cos(turn), std::sin(turn)), across(std::sin(turn), std::cos(turn));
  const cv::Point2d cuff_centre = (shoulder + armpit) / 2 + along * sleeve;
  const cv::Point2d top = cuff_centre - across * (end / 2), under = cuff_centre + across * (end / 2);
  const cv::Point2d neck_corner((body - neck) / 2, 0);
  auto mirror = [&](cv::Point2d p) { return cv::Point2d(body - p.x, p.y); };
  Sketch s;
  s.landmarks = {bottom, armpit, under, top, shoulder, mirror(shoulder), mirror(top), mirror(under), mirror(armpit),
                 mirror(bottom)};
  s.via.resize(10);
  // Shoulder to shoulder: up to the neck's corner, the neckline's dip, the other corner.
  std::vector<cv::Point2d>& neckline = s.via[4];
  neckline.push_back(neck_corner);
  for (int k = 1; k < 12; ++k) {
    const double t = k / 12.0;
    neckline.emplace_back(neck_corner.x + t * neck, neck_depth * std::sin(CV_PI * t));
  }
  neckline.push_back(mirror(neck_corner));
  const double corner = uniform(rng, 0.2, 0.6), pit = uniform(rng, 1.0, 2.0), cuff = uniform(rng, 0.2, 0.6);
  s.round_cm = {corner, pit, cuff, cuff, 0.3, 0.3, cuff, cuff, pit, corner};
  return s;
}

}  // namespace

Result<SpreadGarment> random_garment(const std::string& category, std::mt19937_64& rng, double max_turn_deg) {
  Result<Topology> t = topology(category);
  if (!t) return t.status();
  Sketch s = category == "towel"                 ? towel(rng)
             : category == "trousers"            ? trousers(rng)
             : category == "short_sleeved_shirt" ? shirt(rng, false)
                                                 : shirt(rng, true);
  std::vector<cv::Point2d> outline = draw(s, rng);
  // About the origin, turned.
  cv::Point2d centre(0, 0);
  for (const cv::Point2d& p : s.landmarks) centre += p;
  centre /= static_cast<double>(s.landmarks.size());
  const double a = uniform(rng, -max_turn_deg, max_turn_deg) * CV_PI / 180;
  auto place = [&](cv::Point2d p) {
    p -= centre;
    return cv::Point2d(std::cos(a) * p.x - std::sin(a) * p.y, std::sin(a) * p.x + std::cos(a) * p.y);
  };
  SpreadGarment g;
  g.shape.category = category;
  // A landmark is where an annotator clicks: the outline's point nearest the sketch's corner
  // (on a rounded armpit, the arc's middle, not where its two edges would meet).
  for (const cv::Point2d& corner : s.landmarks) {
    const cv::Point2d* nearest = &outline.front();
    for (const cv::Point2d& p : outline)
      if (cv::norm(p - corner) < cv::norm(*nearest - corner)) nearest = &p;
    g.shape.landmarks.push_back(place(*nearest));
  }
  for (const cv::Point2d& p : outline) g.shape.outline.push_back(place(p));
  const cv::Rect2d box = cv::boundingRect(std::vector<cv::Point2f>(g.shape.outline.begin(), g.shape.outline.end()));
  g.width_cm = box.width;
  g.height_cm = box.height;
  if (signed_area2(g.shape.outline) <= 0)  // the sketches are drawn clockwise on the image
    return Status::error("the " + category + " outline drawn does not run clockwise (a bug in its sketch)");
  return g;
}

}  // namespace graspflow::garment
