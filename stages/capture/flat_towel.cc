#include "stages/capture/flat_towel.h"

#include <cmath>
#include <random>

#include <opencv2/imgproc.hpp>

#include "engine/registry.h"
#include "stages/opencv_threads.h"
#include "stages/payload/truth.h"

namespace graspflow::vision {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

Contract FlatTowelSource::contract() {
  Contract c("capture.flat_towel", "A rigid flat towel turning in front of a stereo pair and a green background");
  c.implements("source 000, section IV (16 views of 12 degrees), with a flat towel");
  c.output<Image>("left", "the left image, rectified");
  c.output<Image>("right", "the right image, rectified");
  c.output<StereoRig>("rig", "the rectified stereo geometry");
  c.output<FrameInfo>("info", "the view's index and rotation");
  c.output<TowelTruth>("truth", "the towel's corners in 3-D and in the left image");
  c.settings<Settings>();
  return c;
}

void FlatTowelSource::Settings::declare(SettingList<Settings>& s) {
  s.add(&Settings::views, "views", "frames", "views rendered").range(1, 100000);
  s.add(&Settings::start_deg, "start_deg", "deg", "rotation of the first view").range(-360, 360);
  s.add(&Settings::step_deg, "step_deg", "deg", "rotation between views").range(-90, 90);
  s.add(&Settings::width, "width", "px", "image width").range(64, 8192);
  s.add(&Settings::height, "height", "px", "image height").range(64, 8192);
  s.add(&Settings::focal_px, "focal_px", "px", "focal length at that width").range(1, 1e5);
  s.add(&Settings::baseline_m, "baseline_m", "m", "distance between the cameras").range(0.001, 10);
  s.add(&Settings::towel_width_m, "towel_width_m", "m", "the towel's width").range(0.05, 5);
  s.add(&Settings::towel_height_m, "towel_height_m", "m", "the towel's height").range(0.05, 5);
  s.add(&Settings::distance_m, "distance_m", "m", "depth of the grip").range(0.1, 20);
  s.add(&Settings::grip_y_m, "grip_y_m", "m", "height of the grip (y points down)").range(-10, 10);
  s.add(&Settings::noise, "noise", "grey levels", "standard deviation of the sensor noise").range(0, 100);
  s.add(&Settings::seed, "seed", "", "seed of the texture and the noise").at_least(0);
  s.add(&Settings::rate, "rate", "frames/s", "pace of the views, as a camera's; 0 for as fast as admitted").range(0, 1000);
}

Status FlatTowelSource::open(const Params& p) {
  settings_ = read_settings<Settings>(p);
  use_engine_threads_only();
  pacer_ = SourcePacer(settings_.rate);
  rig_.size = cv::Size(static_cast<int>(settings_.width), static_cast<int>(settings_.height));
  rig_.focal_px = settings_.focal_px;
  rig_.cx = rig_.size.width / 2.0;
  rig_.cy = rig_.size.height / 2.0;
  rig_.baseline_m = settings_.baseline_m;
  rig_.set_q_from_geometry();
  // Stripes of two colours far from green, with fine texture for the flow and the stereo.
  std::mt19937_64 rng(static_cast<uint64_t>(settings_.seed));
  texture_ = cv::Mat(512, 512, CV_8UC3);
  const cv::Vec3b a(40, 60, 200), b(200, 180, 240);  // BGR: red and pale pink
  std::uniform_int_distribution<int> jitter(-40, 40);
  for (int y = 0; y < texture_.rows; ++y)
    for (int x = 0; x < texture_.cols; ++x) {
      const cv::Vec3b base = ((x + y) / 32) % 2 ? a : b;
      const int j = jitter(rng);
      texture_.at<cv::Vec3b>(y, x) = cv::Vec3b(cv::saturate_cast<uchar>(base[0] + j), cv::saturate_cast<uchar>(base[1] + j),
                                               cv::saturate_cast<uchar>(base[2] + j));
    }
  cv::GaussianBlur(texture_, texture_, cv::Size(0, 0), 1.0);
  sensor_noise_ = sim::SensorNoise(rig_.size, settings_.noise, static_cast<uint64_t>(settings_.seed) + 17);
  return Status::ok();
}

cv::Mat FlatTowelSource::render(const cv::Vec3d corners[4], double eye_x, uint64_t noise_seed) const {
  cv::Mat image(rig_.size, CV_8UC3, cv::Scalar(40, 170, 40));  // the green background
  std::vector<cv::Point2f> quad;
  for (int k = 0; k < 4; ++k) {
    const cv::Vec3d& c = corners[k];
    quad.emplace_back(static_cast<float>(rig_.focal_px * (c[0] - eye_x) / c[2] + rig_.cx),
                      static_cast<float>(rig_.focal_px * c[1] / c[2] + rig_.cy));
  }
  const std::vector<cv::Point2f> square{{0, 0}, {511, 0}, {511, 511}, {0, 511}};
  const cv::Mat h = cv::getPerspectiveTransform(square, quad);
  cv::Mat towel, coverage;
  cv::warpPerspective(texture_, towel, h, rig_.size, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  cv::warpPerspective(cv::Mat(512, 512, CV_32F, cv::Scalar(1.0)), coverage, h, rig_.size, cv::INTER_LINEAR,
                      cv::BORDER_CONSTANT);
  for (int y = 0; y < image.rows; ++y) {
    auto* out = image.ptr<cv::Vec3b>(y);
    const auto* t = towel.ptr<cv::Vec3b>(y);
    const float* w = coverage.ptr<float>(y);
    for (int x = 0; x < image.cols; ++x)
      if (w[x] > 0) out[x] = out[x] * (1 - w[x]) + t[x] * w[x];
  }
  sensor_noise_.add(image, noise_seed);
  return image;
}

Status FlatTowelSource::process(FrameContext& frame) {
  if (produced_ >= settings_.views) {
    frame.end_of_stream();
    return Status::ok();
  }
  if (!pacer_.wait(frame)) {
    frame.end_of_stream();
    return Status::ok();
  }
  const int view = produced_++;
  const double rotation = settings_.start_deg + view * settings_.step_deg;
  // The towel's corners in its own plane, the grip at the origin and one diagonal straight down:
  // the rectangle is turned in its plane by the diagonal's angle.
  const double corner_xy[4][2] = {{0, 0}, {settings_.towel_width_m, 0}, {settings_.towel_width_m, settings_.towel_height_m}, {0, settings_.towel_height_m}};
  const double diag = std::atan2(settings_.towel_height_m, settings_.towel_width_m);  // the diagonal's angle from the x axis
  const double turn = kPi / 2 - diag;                      // turns the diagonal to point down (+y)
  const double r = rotation * kPi / 180;
  cv::Vec3d corners[4];
  TowelTruth truth;
  truth.rotation_deg = rotation;
  for (int k = 0; k < 4; ++k) {
    const double x0 = corner_xy[k][0], y0 = corner_xy[k][1];
    const double x = x0 * std::cos(turn) - y0 * std::sin(turn), y = x0 * std::sin(turn) + y0 * std::cos(turn);
    // Turn about the vertical (y) axis through the grip.
    corners[k] = cv::Vec3d(x * std::cos(r), settings_.grip_y_m + y, settings_.distance_m + x * std::sin(r));
    truth.corners_3d.push_back(corners[k]);
    const cv::Point2f px(static_cast<float>(rig_.focal_px * corners[k][0] / corners[k][2] + rig_.cx),
                         static_cast<float>(rig_.focal_px * corners[k][1] / corners[k][2] + rig_.cy));
    truth.corners_left.push_back(px);
    truth.visible.push_back(px.x >= 0 && px.y >= 0 && px.x < rig_.size.width && px.y < rig_.size.height);
  }
  const uint64_t base = static_cast<uint64_t>(settings_.seed) * 1000003ull + static_cast<uint64_t>(view) * 2;
  frame.out("left", Image{render(corners, 0.0, base), ""});
  frame.out("right", Image{render(corners, rig_.baseline_m, base + 1), ""});
  frame.out("rig", rig_);
  FrameInfo info;
  info.index = view;
  info.rotation_deg = rotation;
  info.has_rotation = true;
  frame.out("info", info);
  frame.out("truth", std::move(truth));
  return Status::ok();
}

}  // namespace graspflow::vision

GRASPFLOW_REGISTER_STAGE(graspflow::vision::FlatTowelSource)
