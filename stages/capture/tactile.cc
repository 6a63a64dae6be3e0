#include "stages/capture/tactile.h"

#include <algorithm>
#include <filesystem>
#include <set>
#include <sstream>

#include "bus/lcm_section.h"
#include "engine/log.h"
#include "engine/registry.h"
#include "stages/lcm_codec.h"
#include "stages/payload/tactile.h"
#include "tactile/message.h"

namespace graspflow::vision {

namespace fs = std::filesystem;

Contract TactileCapture::contract() {
  Contract c("capture.tactile", "Tactile windows: BioTac recordings from a folder, or tactile_t messages from LCM");
  c.implements("source 003, section 2.2.2 (the tactile signals of a rubbing fingertip)");
  c.output<tactile::TactileWindow>("tactile", "one recording, or one message's window");
  c.settings<Settings>();
  return c;
}

void TactileCapture::Settings::declare(SettingList<Settings>& s) {
  s.add(&Settings::data, "data", "", "a folder of recordings (matM/matM_N_bio.csv) or one such file");
  s.add(&Settings::materials, "materials", "", "recordings: only these materials, e.g. \"1,2,3\"; empty: all");
  s.add(&Settings::channel, "channel", "", "live: the channel of graspflow_msgs.tactile_t messages, instead of data");
  s.add(&Settings::url, "url", "", "live: the LCM URL; empty: the graph's lcm.url");
  s.add(&Settings::frames, "frames", "windows", "end after this many windows; 0: all recordings, or live until the timeout")
      .range(0, 1LL << 40);
  s.add(&Settings::timeout_s, "timeout_s", "s", "live: end when no window has come for this long; 0: wait forever")
      .range(0, 1e9);
  s.add(&Settings::queue, "queue", "windows", "live: windows kept while the pipeline is busy; beyond, the oldest is "
              "dropped and counted").range(1, 1024);
  s.rule([](const Settings& t) {
    if (t.data.empty() == t.channel.empty())
      return Status::error("capture.tactile reads recordings (data: DIR) or listens live (channel: NAME): give one");
    return Status::ok();
  });
}

Status TactileCapture::open(const Params& p) {
  settings_ = read_settings<Settings>(p);
  if (!settings_.channel.empty()) {
    auto bus = bus::LcmBus::open(bus::stage_url(settings_.url, p));
    if (!bus) return bus.status();
    live_.open(*bus, settings_.channel, static_cast<size_t>(settings_.queue));
    live_mode_ = true;
    return Status::ok();
  }
  std::set<int> wanted;
  std::stringstream list(settings_.materials);
  for (std::string item; std::getline(list, item, ',');) {
    item.erase(std::remove(item.begin(), item.end(), ' '), item.end());
    if (item.empty()) continue;
    try {
      size_t used = 0;
      wanted.insert(std::stoi(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      return Status::error("materials: '" + item + "' is not a material number (e.g. \"1,2,3\")");
    }
  }
  std::error_code ec;
  if (fs::is_regular_file(settings_.data, ec)) {
    files_ = {{settings_.data, 0, 0}};
  } else {
    auto found = tactile::list_biotac_recordings(settings_.data);
    if (!found) return found.status();
    for (const auto& f : *found)
      if (wanted.empty() || wanted.count(f.material)) files_.push_back(f);
    if (files_.empty()) return Status::error(settings_.data + ": no recording of materials " + settings_.materials);
  }
  return Status::ok();
}

Status TactileCapture::process(FrameContext& frame) {
  if (settings_.frames > 0 && emitted_ >= settings_.frames) {
    frame.end_of_stream();
    return Status::ok();
  }
  if (live_mode_) {
    graspflow_msgs::tactile_t msg;
    if (!live_.next(frame, settings_.timeout_s, msg)) {
      frame.end_of_stream();
      return Status::ok();
    }
    frame.set_capture_time(Clock::now());
    if (msg.header.seq >= 0) frame.set_source_seq(static_cast<uint64_t>(msg.header.seq));
    frame.continue_provenance(arrived_with(msg.header));
    auto window = tactile::from_message(msg);
    if (!window)
      return Status::error("channel " + settings_.channel + ", window " + std::to_string(msg.header.seq) + " from '" +
                           msg.sensor + "': " + window.message());
    frame.out("tactile", std::move(*window));
    ++emitted_;
    return Status::ok();
  }
  if (next_ >= files_.size()) {
    frame.end_of_stream();
    return Status::ok();
  }
  const tactile::RecordingFile& file = files_[next_++];
  frame.set_capture_time(Clock::now());
  auto window = tactile::read_biotac_csv(file.path);
  if (!window) return window.status();  // names the file and line; the next frame reads the next file
  frame.out("tactile", std::move(*window));
  ++emitted_;
  return Status::ok();
}

Status TactileCapture::close() {
  if (const int64_t dropped = live_.close(); dropped > 0)
    log_note("capture.tactile: " + std::to_string(dropped) + " messages on " + settings_.channel +
             " dropped before the pipeline (queue full or not a tactile_t)");
  return Status::ok();
}

}  // namespace graspflow::vision

GRASPFLOW_REGISTER_STAGE(graspflow::vision::TactileCapture)
