// publish.lcm: publishes whatever arrives on its `in` port as an LCM message on a channel named
// in the graph file (docs/lcm.md lists the port types and their messages).
//
// Serial, so that messages go out in frame order: a subscriber sees header.seq increase. The
// message's header carries the frame's sequence number, the time of publication and the sender
// "graspflow/GRAPH/STAGE". A port type that no message carries fails the first frame with an
// error that lists those that do; LCM refusing a message (too large for the transport) fails
// that frame, and the engine counts it.
#pragma once

#include <atomic>
#include <memory>
#include <string>

#include "bus/bus.h"
#include "engine/stage.h"

namespace graspflow::vision {

class LcmPublish : public Stage {
 public:
  struct Settings {
    std::string channel;
    std::string url;
    std::string encoding = "png";
    static void declare(SettingList<Settings>& s);
  };
  static Contract contract();
  Status open(const Params& params) override;
  Status process(FrameContext& frame) override;

 private:
  Settings settings_;
  std::shared_ptr<bus::LcmBus> bus_;
  std::string sender_;
};

}  // namespace graspflow::vision
