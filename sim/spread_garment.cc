#include "sim/spread_garment.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include <opencv2/imgproc.hpp>

namespace graspflow::sim {

namespace {

double uniform(std::mt19937_64& rng, double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }

/// Smooth noise of about unit spread: normal values on a grid `cell` px apart, interpolated.
cv::Mat smooth_noise(cv::Size size, double cell, std::mt19937_64& rng) {
  const cv::Size grid(static_cast<int>(size.width / cell) + 3, static_cast<int>(size.height / cell) + 3);
  cv::Mat coarse(grid, CV_32F);
  std::normal_distribution<float> normal(0, 1);
  for (int y = 0; y < grid.height; ++y)
    for (int x = 0; x < grid.width; ++x) coarse.at<float>(y, x) = normal(rng);
  cv::Mat fine;
  cv::resize(coarse, fine, cv::Size(static_cast<int>(grid.width * cell), static_cast<int>(grid.height * cell)), 0, 0,
             cv::INTER_CUBIC);
  return fine(cv::Rect(cv::Point(static_cast<int>(cell), static_cast<int>(cell)), size)).clone();
}

/// Wooden planks along x: a tint per plank, grain that waves along it, dark joints, a few knots.
cv::Mat wood(cv::Size size, std::mt19937_64& rng) {
  const cv::Vec3f base(static_cast<float>(uniform(rng, 45, 75)), static_cast<float>(uniform(rng, 95, 130)),
                       static_cast<float>(uniform(rng, 150, 195)));
  const cv::Mat warp = smooth_noise(size, 90, rng), fine = smooth_noise(size, 3, rng);
  cv::Mat out(size, CV_32FC3);
  int top = -static_cast<int>(uniform(rng, 0, 150));
  while (top < size.height) {
    const int height = static_cast<int>(uniform(rng, 130, 210));
    const float tint = static_cast<float>(uniform(rng, 0.85, 1.12));
    const double period = uniform(rng, 5, 12), bend = uniform(rng, 10, 30), phase = uniform(rng, 0, 2 * CV_PI);
    for (int y = std::max(0, top); y < std::min(size.height, top + height); ++y) {
      const float* w = warp.ptr<float>(y);
      const float* f = fine.ptr<float>(y);
      cv::Vec3f* o = out.ptr<cv::Vec3f>(y);
      const bool joint = y - top < 2;
      for (int x = 0; x < size.width; ++x) {
        const double grain = std::sin(2 * CV_PI * (y - top + bend * w[x]) / period + phase);
        const float shade = joint ? 0.45f : tint * static_cast<float>(0.86 + 0.07 * grain + 0.03 * f[x]);
        o[x] = base * shade;
      }
    }
    top += height;
  }
  const int knots = std::uniform_int_distribution<int>(0, 3)(rng);
  for (int k = 0; k < knots; ++k) {
    const cv::Point c(static_cast<int>(uniform(rng, 0, size.width)), static_cast<int>(uniform(rng, 0, size.height)));
    const cv::Size axes(static_cast<int>(uniform(rng, 10, 25)), static_cast<int>(uniform(rng, 5, 10)));
    cv::ellipse(out, c, axes, 0, 0, 360, cv::Scalar(base[0] * 0.55, base[1] * 0.55, base[2] * 0.55), cv::FILLED,
                cv::LINE_AA);
  }
  cv::GaussianBlur(out, out, cv::Size(3, 3), 0);
  return out;
}

/// A cloth colour well away from the table's browns (hue 5 to 28 of OpenCV's 180): a garment
/// of the table's colour is not told from it by colour (docs/garments.md, limits).
cv::Vec3f cloth_colour(std::mt19937_64& rng) {
  double hue = uniform(rng, 0, 180 - 23);
  if (hue >= 5) hue += 23;
  const bool grey = std::bernoulli_distribution(0.2)(rng);
  cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar(hue, grey ? uniform(rng, 0, 25) : uniform(rng, 70, 230),
                                        grey ? uniform(rng, 40, 235) : uniform(rng, 60, 230)));
  cv::Mat bgr;
  cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
  const cv::Vec3b c = bgr.at<cv::Vec3b>(0, 0);
  return {static_cast<float>(c[0]), static_cast<float>(c[1]), static_cast<float>(c[2])};
}

}  // namespace

Result<SpreadGarmentView> render_spread_garment(const std::string& category, const SpreadGarmentCamera& camera,
                                                std::mt19937_64& rng) {
  const double usable_w = camera.size.width * (1 - 2 * camera.margin), usable_h = camera.size.height * (1 - 2 * camera.margin);
  std::optional<garment::SpreadGarment> g;
  for (int attempt = 0; attempt < 200 && !g; ++attempt) {
    Result<garment::SpreadGarment> drawn = garment::random_garment(category, rng);
    if (!drawn) return drawn.status();
    if (drawn->width_cm / camera.cm_per_px <= usable_w && drawn->height_cm / camera.cm_per_px <= usable_h) g = *drawn;
  }
  if (!g)
    return Status::error("no " + category + " of 200 drawn fits a " + std::to_string(camera.size.width) + "x" +
                         std::to_string(camera.size.height) + " view at " + std::to_string(camera.cm_per_px) +
                         " cm per pixel");
  // Placed at random where it keeps its margin.
  double min_x = 1e300, min_y = 1e300, max_x = -1e300, max_y = -1e300;
  for (const cv::Point2d& p : g->shape.outline) {
    min_x = std::min(min_x, p.x), max_x = std::max(max_x, p.x);
    min_y = std::min(min_y, p.y), max_y = std::max(max_y, p.y);
  }
  const double k = 1 / camera.cm_per_px;
  const double ox = camera.size.width * camera.margin - min_x * k +
                    uniform(rng, 0, std::max(0.0, usable_w - (max_x - min_x) * k));
  const double oy = camera.size.height * camera.margin - min_y * k +
                    uniform(rng, 0, std::max(0.0, usable_h - (max_y - min_y) * k));
  SpreadGarmentView view;
  view.cm_per_px = camera.cm_per_px;
  view.truth.category = category;
  for (const cv::Point2d& p : g->shape.landmarks) view.truth.landmarks.emplace_back(ox + p.x * k, oy + p.y * k);
  for (const cv::Point2d& p : g->shape.outline) view.truth.outline.emplace_back(ox + p.x * k, oy + p.y * k);

  // The garment's coverage, anti-aliased at 1/16 px.
  std::vector<cv::Point> fixed;
  for (const cv::Point2d& p : view.truth.outline)
    fixed.emplace_back(static_cast<int>(std::lround(p.x * 16)), static_cast<int>(std::lround(p.y * 16)));
  cv::Mat cover8(camera.size, CV_8U, cv::Scalar(0));
  cv::fillPoly(cover8, std::vector<std::vector<cv::Point>>{fixed}, cv::Scalar(255), cv::LINE_AA, 4);
  cv::Mat cover;
  cover8.convertTo(cover, CV_32F, 1 / 255.0);

  // The cloth: colour, weave, wrinkles, the rim where its edge curls down.
  const cv::Vec3f a = cloth_colour(rng), b = std::bernoulli_distribution(0.5)(rng) ? cloth_colour(rng) : a * 0.72f;
  const int weave = std::uniform_int_distribution<int>(0, 2)(rng);
  view.cloth = std::string(weave == 0 ? "plain" : weave == 1 ? "stripes" : "checks");
  const double period = uniform(rng, 14, 60), turn = uniform(rng, 0, CV_PI);
  const double wrinkle_period = uniform(rng, 60, 160), wrinkle_turn = uniform(rng, 0, CV_PI);
  const double wrinkle_depth = uniform(rng, 0.03, 0.09);
  const cv::Mat wrinkle_warp = smooth_noise(camera.size, 120, rng), shade_noise = smooth_noise(camera.size, 300, rng);
  cv::Mat inside;
  cv::threshold(cover8, inside, 0, 255, cv::THRESH_BINARY);
  cv::Mat rim;
  cv::distanceTransform(inside, rim, cv::DIST_L2, 3);
  const cv::Mat table = wood(camera.size, rng);
  cv::Mat image(camera.size, CV_32FC3);
  for (int y = 0; y < camera.size.height; ++y) {
    const float* c = cover.ptr<float>(y);
    const float* ww = wrinkle_warp.ptr<float>(y);
    const float* sn = shade_noise.ptr<float>(y);
    const float* r = rim.ptr<float>(y);
    const cv::Vec3f* t = table.ptr<cv::Vec3f>(y);
    cv::Vec3f* o = image.ptr<cv::Vec3f>(y);
    for (int x = 0; x < camera.size.width; ++x) {
      if (c[x] <= 0) {
        o[x] = t[x];
        continue;
      }
      const double u = x * std::cos(turn) + y * std::sin(turn), v = -x * std::sin(turn) + y * std::cos(turn);
      bool second = false;
      if (weave == 1) second = std::fmod(u + 1e6, period) < period / 2;
      if (weave == 2) second = (std::fmod(u + 1e6, period) < period / 2) != (std::fmod(v + 1e6, period) < period / 2);
      const double w = x * std::cos(wrinkle_turn) + y * std::sin(wrinkle_turn);
      const double shade = (1 + wrinkle_depth * std::sin(2 * CV_PI * w / wrinkle_period + 2.5 * ww[x]) + 0.04 * sn[x]) *
                           (1 - 0.18 * std::max(0.0, 1 - r[x] / 4.0));
      const cv::Vec3f cloth = (second ? b : a) * static_cast<float>(shade);
      o[x] = cloth * c[x] + t[x] * (1 - c[x]);
    }
  }
  // The camera: optics and sensor noise.
  cv::GaussianBlur(image, image, cv::Size(0, 0), 0.7);
  cv::Mat noise(camera.size, CV_32FC3);
  std::normal_distribution<float> normal(0, 2.5f);
  for (int y = 0; y < noise.rows; ++y)
    for (int x = 0; x < noise.cols; ++x) noise.at<cv::Vec3f>(y, x) = cv::Vec3f(normal(rng), normal(rng), normal(rng));
  image += noise;
  image.convertTo(view.bgr, CV_8UC3);
  return view;
}

}  // namespace graspflow::sim
