#include "stages/capture/lcm_rgbd.h"

#include <cstdlib>

#include "bus/lcm_section.h"
#include "engine/log.h"
#include "engine/registry.h"
#include "stages/lcm_codec.h"
#include "stages/payload/depth.h"
#include "stages/payload/image.h"

namespace graspflow::vision {

namespace {
constexpr int64_t kGripHistoryUs = 2'000'000;
}  // namespace

Contract LcmRgbdCapture::contract() {
  Contract c("capture.lcm_rgbd", "A live RGB-D camera from two LCM image channels, colour and depth, paired by frame "
                                 "number; the holding arm's tool as the frame's grip");
  c.output<Image>("left", "the colour image");
  c.output<DepthImage>("depth", "the depth registered to it, metres, with the intrinsics");
  c.output<FrameInfo>("info", "index: the sender's frame number (header.seq); grips: the holding arm's tool, projected");
  c.settings<Settings>();
  return c;
}

void LcmRgbdCapture::Settings::declare(SettingList<Settings>& s) {
  s.add(&Settings::color_channel, "color_channel", "", "the colour images' channel (graspflow_msgs.image_t)");
  s.add(&Settings::depth_channel, "depth_channel", "", "the depth images' channel (image_t, mono16 millimetres)");
  s.add(&Settings::url, "url", "", "the LCM URL; empty: the graph's lcm.url");
  s.add(&Settings::frames, "frames", "frames", "end after this many frames; 0: when the timeout passes")
      .range(0, 1LL << 40);
  s.add(&Settings::timeout_s, "timeout_s", "s", "end when no image has come for this long; 0: wait forever")
      .range(0, 1e9);
  s.add(&Settings::queue, "queue", "images", "images kept per channel while the pipeline is busy; beyond, the "
              "oldest is dropped and counted").range(1, 1024);
  s.add(&Settings::focal_px, "focal_px", "px", "the focal length at focal_width_px width (scaled with the images' "
              "width)").range(1, 1e5);
  s.add(&Settings::focal_width_px, "focal_width_px", "px", "the image width focal_px is given at").range(1, 100000);
  s.add(&Settings::grip_channel, "grip_channel", "", "the holding arm's status channel (arm_status_t), whose tool "
              "point is the frame's grip; empty: no grip");
  s.include(&Settings::camera);
}

Status LcmRgbdCapture::open(const Params& p) {
  settings_ = read_settings<Settings>(p);
  if (settings_.color_channel == settings_.depth_channel)
    return Status::error("color_channel and depth_channel are both '" + settings_.color_channel + "'");
  pose_ = settings_.camera.pose();
  auto bus = bus::LcmBus::open(bus::stage_url(settings_.url, p));
  if (!bus) return bus.status();
  bus_ = *bus;
  images_.open(bus_, settings_.color_channel, settings_.depth_channel, static_cast<size_t>(settings_.queue));
  if (!settings_.grip_channel.empty())
    grip_sub_ = bus_->subscribe<graspflow_msgs::arm_status_t>(
        settings_.grip_channel, [this](const graspflow_msgs::arm_status_t& m, const bus::LcmBus::Received&) {
          std::lock_guard lock(grip_mutex_);
          grips_.emplace_back(m.header.utime, cv::Vec3d(m.position[0], m.position[1], m.position[2]));
          while (!grips_.empty() && grips_.front().first < m.header.utime - kGripHistoryUs) grips_.pop_front();
        });
  return Status::ok();
}

std::optional<cv::Vec3d> LcmRgbdCapture::grip_at(int64_t utime) {
  std::lock_guard lock(grip_mutex_);
  std::optional<cv::Vec3d> best;
  int64_t nearest = 0;
  for (const auto& [t, p] : grips_)
    if (!best || std::llabs(t - utime) < nearest) best = p, nearest = std::llabs(t - utime);
  return best;
}

std::optional<cv::Point2f> LcmRgbdCapture::project(const CameraPose& pose, const cv::Vec3d& base, double f,
                                                   cv::Size size) {
  const cv::Vec3d c = pose.to_camera(base);
  if (c[2] <= 0.01) return std::nullopt;
  const cv::Point2f px(static_cast<float>(f * c[0] / c[2] + size.width / 2.0),
                       static_cast<float>(f * c[1] / c[2] + size.height / 2.0));
  if (px.x < 0 || px.y < 0 || px.x >= size.width || px.y >= size.height) return std::nullopt;
  return px;
}

Status LcmRgbdCapture::process(FrameContext& frame) {
  if (settings_.frames > 0 && emitted_ >= settings_.frames) {
    frame.end_of_stream();
    return Status::ok();
  }
  graspflow_msgs::image_t colour_msg, depth_msg;
  if (!images_.next(frame, settings_.timeout_s, colour_msg, depth_msg)) {
    frame.end_of_stream();
    return Status::ok();
  }
  frame.set_capture_time(Clock::now());
  if (colour_msg.header.seq >= 0) frame.set_source_seq(static_cast<uint64_t>(colour_msg.header.seq));
  frame.continue_provenance(arrived_with(colour_msg.header));
  const std::string what = "frame " + std::to_string(colour_msg.header.seq) + " on ";
  auto colour = from_message(colour_msg);
  if (!colour) return Status::error(what + settings_.color_channel + ": " + colour.message());
  auto mm = millimetres_from_message(depth_msg);
  if (!mm) return Status::error(what + settings_.depth_channel + ": " + mm.message());
  if (mm->size() != colour->bgr.size())
    return Status::error(what + settings_.depth_channel + ": the depth is " + std::to_string(mm->cols) + "x" +
                         std::to_string(mm->rows) + " px, the colour " + std::to_string(colour->bgr.cols) + "x" +
                         std::to_string(colour->bgr.rows));
  DepthImage depth;
  mm->convertTo(depth.metres, CV_32F, 0.001);
  depth.fx = depth.fy = settings_.focal_px * mm->cols / static_cast<double>(settings_.focal_width_px);
  depth.cx = mm->cols / 2.0;
  depth.cy = mm->rows / 2.0;
  depth.source = "lcm frame " + std::to_string(depth_msg.header.seq) + " on " + settings_.depth_channel;
  FrameInfo info;
  info.index = static_cast<int>(colour_msg.header.seq);
  if (!settings_.grip_channel.empty()) {
    const auto tool = grip_at(colour_msg.header.utime);
    const auto px = tool ? project(pose_, *tool, depth.fx, mm->size()) : std::nullopt;
    if (px) info.grips.push_back(*px);
    else ++without_grip_;
  }
  frame.out("left", std::move(*colour));
  frame.out("depth", std::move(depth));
  frame.out("info", info);
  ++emitted_;
  return Status::ok();
}

Status LcmRgbdCapture::close() {
  grip_sub_.reset();
  const int64_t dropped = images_.close(), unpaired = images_.unpaired();
  if (dropped + unpaired > 0)
    log_note("capture.lcm_rgbd: " + std::to_string(dropped) + " images dropped before the pipeline (queue full or not "
             "an image_t), " + std::to_string(unpaired) + " without their colour or depth");
  if (without_grip_ > 0)
    log_note("capture.lcm_rgbd: " + std::to_string(without_grip_) + " of " + std::to_string(emitted_) +
             " frames without a grip (no status on " + settings_.grip_channel + ", or its tool out of view)");
  return Status::ok();
}

}  // namespace graspflow::vision

GRASPFLOW_REGISTER_STAGE(graspflow::vision::LcmRgbdCapture)
