#include "stages/capture/lcm_stereo.h"

#include "bus/lcm_section.h"
#include "engine/log.h"
#include "engine/registry.h"
#include "stages/lcm_codec.h"
#include "stages/payload/image.h"

namespace graspflow::vision {

Contract LcmStereoCapture::contract() {
  Contract c("capture.lcm_stereo", "A live stereo pair from two LCM image channels, paired by frame number");
  c.output<Image>("left", "the left image, rectified");
  c.output<Image>("right", "the right image, rectified");
  c.output<StereoRig>("rig", "the rectified stereo geometry, from the parameters and the images' size");
  c.output<FrameInfo>("info", "index: the sender's frame number (header.seq)");
  c.settings<Settings>();
  return c;
}

void LcmStereoCapture::Settings::declare(SettingList<Settings>& s) {
  s.add(&Settings::left_channel, "left_channel", "", "the left images' channel (graspflow_msgs.image_t)");
  s.add(&Settings::right_channel, "right_channel", "", "the right images' channel");
  s.add(&Settings::url, "url", "", "the LCM URL; empty: the graph's lcm.url");
  s.add(&Settings::frames, "frames", "frames", "end after this many pairs; 0: when the timeout passes")
      .range(0, 1LL << 40);
  s.add(&Settings::timeout_s, "timeout_s", "s", "end when no image has come for this long; 0: wait forever")
      .range(0, 1e9);
  s.add(&Settings::queue, "queue", "images", "images kept per eye while the pipeline is busy; beyond, the oldest "
              "is dropped and counted").range(1, 1024);
  s.add(&Settings::focal_px, "focal_px", "px", "the rectified focal length at 1632 px width (scaled with the "
              "images' width)").range(1, 1e5);
  s.add(&Settings::baseline_m, "baseline_m", "m", "distance between the optical centres").range(0.001, 10);
}

Status LcmStereoCapture::open(const Params& p) {
  settings_ = read_settings<Settings>(p);
  if (settings_.left_channel == settings_.right_channel)
    return Status::error("left_channel and right_channel are both '" + settings_.left_channel + "'");
  auto bus = bus::LcmBus::open(bus::stage_url(settings_.url, p));
  if (!bus) return bus.status();
  eyes_.open(*bus, settings_.left_channel, settings_.right_channel, static_cast<size_t>(settings_.queue));
  return Status::ok();
}

Status LcmStereoCapture::process(FrameContext& frame) {
  if (settings_.frames > 0 && emitted_ >= settings_.frames) {
    frame.end_of_stream();
    return Status::ok();
  }
  graspflow_msgs::image_t left_msg, right_msg;
  if (!eyes_.next(frame, settings_.timeout_s, left_msg, right_msg)) {
    frame.end_of_stream();
    return Status::ok();
  }
  frame.set_capture_time(Clock::now());
  if (left_msg.header.seq >= 0) frame.set_source_seq(static_cast<uint64_t>(left_msg.header.seq));
  frame.continue_provenance(arrived_with(left_msg.header));
  const std::string what = "frame " + std::to_string(left_msg.header.seq) + " on ";
  auto left = from_message(left_msg);
  if (!left) return Status::error(what + settings_.left_channel + ": " + left.message());
  auto right = from_message(right_msg);
  if (!right) return Status::error(what + settings_.right_channel + ": " + right.message());
  if (left->bgr.size() != right->bgr.size())
    return Status::error(what + settings_.left_channel + " and " + settings_.right_channel + ": the eyes' sizes differ");
  StereoRig rig;
  rig.size = left->bgr.size();
  rig.focal_px = settings_.focal_px * rig.size.width / 1632.0;
  rig.cx = rig.size.width / 2.0;
  rig.cy = rig.size.height / 2.0;
  rig.baseline_m = settings_.baseline_m;
  rig.set_q_from_geometry();
  FrameInfo info;
  info.index = static_cast<int>(left_msg.header.seq);
  frame.out("left", std::move(*left));
  frame.out("right", std::move(*right));
  frame.out("rig", rig);
  frame.out("info", info);
  ++emitted_;
  return Status::ok();
}

Status LcmStereoCapture::close() {
  const int64_t dropped = eyes_.close(), unpaired = eyes_.unpaired();
  if (dropped + unpaired > 0)
    log_note("capture.lcm_stereo: " + std::to_string(dropped) + " images dropped before the pipeline (queue full or "
             "not an image_t), " + std::to_string(unpaired) + " without their other eye");
  return Status::ok();
}

}  // namespace graspflow::vision

GRASPFLOW_REGISTER_STAGE(graspflow::vision::LcmStereoCapture)
