#include "stages/publish/lcm.h"

#include "engine/registry.h"
#include "stages/lcm_codec.h"

namespace graspflow::vision {

Contract LcmPublish::contract() {
  Contract c("publish.lcm", "Publishes its input on an LCM channel, one message per frame, in frame order");
  c.input_any("in", "image, corners2d, corners3d or grasps (docs/lcm.md: the message of each)");
  c.param_string("channel", "", "", "the LCM channel (required), e.g. GRASPFLOW_GRASP_PLAN");
  c.param_string("url", "", "", "LCM URL; empty: the graph's lcm.url");
  c.param_string("encoding", "png", "", "images only: how the pixels travel").one_of({"png", "jpeg", "bgr8"});
  c.serial();
  return c;
}

Status LcmPublish::open(const Params& p) {
  channel_ = p.get_string("channel");
  if (channel_.empty()) return Status::error("publish.lcm needs a channel (params: { channel: NAME })");
  encoding_ = p.get_string("encoding");
  const auto& around = p.surroundings();
  sender_ = "graspflow/" + around.graph + "/" + around.stage;
  std::string error;
  bus_ = bus::LcmBus::open(p.get_string("url").empty() ? around.lcm_url : p.get_string("url"), error);
  if (!bus_) return Status::error(error);
  return Status::ok();
}

Status LcmPublish::process(FrameContext& frame) {
  const Packet& packet = frame.packet("in");
  const PortEncoder* encoder = find_port_encoder(packet.type());
  if (!encoder) {
    std::string known;
    for (const auto& e : port_encoders()) known += (known.empty() ? "" : ", ") + e.port_type;
    return Status::error("publish.lcm: no LCM message carries this port's type (publishable: " + known + ")");
  }
  const std::vector<uint8_t> bytes = encoder->encode(packet, make_header(frame.seq(), sender_), encoding_);
  if (!bus_->publish_raw(channel_, bytes.data(), static_cast<unsigned>(bytes.size())))
    return Status::error("LCM refused a " + std::to_string(bytes.size()) + "-byte " + encoder->lcm_type +
                         " on " + channel_);
  return Status::ok();
}

}  // namespace graspflow::vision

GRASPFLOW_REGISTER_STAGE(graspflow::vision::LcmPublish)
