#include "stages/publish/lcm.h"

#include "bus/lcm_section.h"
#include "engine/registry.h"
#include "stages/lcm_codec.h"

namespace graspflow::vision {

Contract LcmPublish::contract() {
  Contract c("publish.lcm", "Publishes its input on an LCM channel, one message per frame, in frame order");
  c.input_any("in", "image, corners2d, corners3d or grasps (docs/lcm.md: the message of each)");
  c.settings<Settings>();
  c.serial();
  c.reads_provenance();  // stamped into the header: header_t.provenance
  return c;
}

void LcmPublish::Settings::declare(SettingList<Settings>& s) {
  s.add(&Settings::channel, "channel", "", "the LCM channel (required), e.g. GRASPFLOW_GRASP_PLAN");
  s.add(&Settings::url, "url", "", "LCM URL; empty: the graph's lcm.url");
  s.add(&Settings::encoding, "encoding", "", "images only: how the pixels travel").one_of({"png", "jpeg", "bgr8"});
}

Status LcmPublish::open(const Params& p) {
  settings_ = read_settings<Settings>(p);
  if (settings_.channel.empty()) return Status::error("publish.lcm needs a channel (params: { channel: NAME })");
  const auto& around = p.surroundings();
  sender_ = "graspflow/" + around.graph + "/" + around.stage;
  auto bus = bus::LcmBus::open(bus::stage_url(settings_.url, p));
  if (!bus) return bus.status();
  bus_ = *bus;
  return Status::ok();
}

Status LcmPublish::process(FrameContext& frame) {
  const Packet& packet = frame.packet("in");
  const PortCodec* encoder = find_port_codec(packet.type());
  if (!encoder) {
    std::string known;
    for (const auto& e : port_codecs()) known += (known.empty() ? "" : ", ") + e.port_type;
    return Status::error("publish.lcm: no LCM message carries this port's type (publishable: " + known + ")");
  }
  std::vector<uint8_t> bytes;
  encoder->encode(packet, make_header(frame.source_seq(), sender_, frame.provenance()), settings_.encoding, bytes);
  if (!bus_->publish_raw(settings_.channel, bytes.data(), static_cast<unsigned>(bytes.size())))
    return Status::error("LCM refused a " + std::to_string(bytes.size()) + "-byte " + encoder->lcm_type +
                         " on " + settings_.channel);
  return Status::ok();
}

}  // namespace graspflow::vision

GRASPFLOW_REGISTER_STAGE(graspflow::vision::LcmPublish)
