#include "split/link.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>
#include <set>
#include <tuple>

#include "bus/provenance.h"
#include "bus/wire.h"
#include "stages/lcm_codec.h"

namespace graspflow::split {

namespace {

using namespace std::chrono_literals;

/// How long a sender waits for a grant before it probes (and again after each probe).
constexpr auto kProbeAfter = 2s;
/// How often a receiver sends its grants again, whether they changed or not.
constexpr auto kGrantEvery = 500ms;

double seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

std::string mib(uint64_t bytes) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f MiB", static_cast<double>(bytes) / (1 << 20));
  return buf;
}

/// A run's number: nonzero, and unlikely to be any other run's.
int64_t draw_session() {
  std::random_device rd;
  const uint64_t v = (static_cast<uint64_t>(rd()) << 32) ^ rd() ^ static_cast<uint64_t>(utime_now());
  return static_cast<int64_t>(v >> 1) | 1;
}

/// The records of one frame that came over several links: every call once, in the order they
/// ended; the capture time and origin of the earliest.
Provenance merged(std::vector<Provenance> records) {
  Provenance out = std::move(records.front());
  std::set<std::tuple<std::string, std::string, int64_t>> seen;
  for (const StageCall& c : out.stages) seen.insert({c.process, c.stage, c.start_utime});
  for (size_t i = 1; i < records.size(); ++i) {
    Provenance& p = records[i];
    if (p.capture_utime && (!out.capture_utime || p.capture_utime < out.capture_utime)) {
      out.capture_utime = p.capture_utime;
      out.origin = p.origin;
    }
    out.sent_utime = std::max(out.sent_utime, p.sent_utime);
    for (StageCall& c : p.stages)
      if (seen.insert({c.process, c.stage, c.start_utime}).second) out.stages.push_back(std::move(c));
  }
  std::stable_sort(out.stages.begin(), out.stages.end(),
                   [](const StageCall& a, const StageCall& b) { return a.end_utime < b.end_utime; });
  return out;
}

}  // namespace

// --- PartSend ---------------------------------------------------------------------------------

Contract PartSend::contract_for(const Link& link) {
  Contract c("part.send", "Sends each frame's crossing ports to part '" + link.to + "' on " + link.channel);
  for (const CrossingPort& p : link.ports)
    c.inputs.push_back({p.name, PortType::any(), true, "a " + p.type.name + " for part '" + link.to + "'"});
  c.serial();             // frames go out in frame order, numbered in that order
  c.reads_provenance();   // the frame's record goes with it
  return c;
}

Status PartSend::open(const Params& params) {
  sender_ = "graspflow/" + end_.graph + "/" + end_.part + "/" + params.surroundings().stage;
  session_ = draw_session();
  auto bus = bus::LcmBus::open(end_.url);
  if (!bus) return bus.status();
  bus_ = *bus;
  credits_ = bus_->subscribe<graspflow_msgs::part_credit_t>(
      link_.credit_channel, [this](const graspflow_msgs::part_credit_t& m, const bus::LcmBus::Received&) {
        if (m.graph != end_.graph || m.from_part != link_.from || m.to_part != link_.to) return;
        // Before the receiver has seen a frame it grants any run (session 0); after, only its own.
        if (m.session != 0 && m.session != session_) return;
        std::lock_guard lock(mutex_);
        heard_receiver_ = true;
        if (m.granted > granted_) {
          granted_ = m.granted;
          granted_changed_.notify_all();
        }
      });
  return Status::ok();
}

graspflow_msgs::part_frame_t PartSend::message(graspflow_msgs::header_t header) const {
  graspflow_msgs::part_frame_t m;
  m.header = std::move(header);
  m.graph = end_.graph;
  m.from_part = link_.from;
  m.to_part = link_.to;
  m.session = session_;
  m.sent = sent_;
  m.end = false;
  m.probe = false;
  m.num_ports = 0;
  return m;
}

void PartSend::publish_marker(bool end) {
  graspflow_msgs::part_frame_t m = message(vision::make_header(0, sender_));
  m.end = end;
  m.probe = !end;
  bus_->publish(link_.channel, m);
}

Result<PartSend::Grant> PartSend::wait_for_grant(FrameContext& frame) {
  std::unique_lock lock(mutex_);
  if (sent_ < granted_) return Grant::Go;
  if (end_.realtime) {  // a real-time graph does not wait: the frame is dropped here, counted
    ++dropped_no_grant_;
    return Grant::Dropped;
  }
  const auto began = Clock::now();
  auto probe_at = began + kProbeAfter;
  while (sent_ >= granted_) {
    if (frame.stop_requested())
      return Status::error("the run stopped while frame " + std::to_string(frame.source_seq()) +
                           " waited for part '" + link_.to + "' to take it");
    granted_changed_.wait_until(lock, std::min(probe_at, Clock::now() + 100ms));
    const auto now = Clock::now();
    if (sent_ < granted_) break;
    if (now >= probe_at) {
      lock.unlock();
      publish_marker(false);  // "this many went": the receiver grants again what was lost
      lock.lock();
      ++probes_;
      probe_at = now + kProbeAfter;
    }
    if (seconds(now - began) > end_.timeout_s)
      return Status::error(std::string(heard_receiver_ ? "part '" + link_.to + "' has taken no frame" :
                                                         "part '" + link_.to + "' has not answered") +
                           " for " + std::to_string(static_cast<int>(end_.timeout_s)) + " s (grants on " +
                           link_.credit_channel + "): is `graspflow run GRAPH --process " + link_.to +
                           "` running, on a network that carries this LCM URL (" + end_.url + ")?");
  }
  waited_s_ += seconds(Clock::now() - began);
  return Grant::Go;
}

bool PartSend::unread(const CrossingPort& port, const std::vector<const Packet*>& packets) {
  if (port.readers_skipped_by.empty()) return false;
  return std::all_of(port.readers_skipped_by.begin(), port.readers_skipped_by.end(), [&](const std::vector<int>& by) {
    return std::any_of(by.begin(), by.end(), [&](int k) { return packets[static_cast<size_t>(k)] == nullptr; });
  });
}

Status PartSend::process(FrameContext& frame) {
  if (!gave_up_.empty()) {  // said once, as the frame's failure; the run fails at close()
    ++not_sent_;
    return Status::ok();
  }
  const auto grant = wait_for_grant(frame);
  if (!grant) {
    if (!frame.stop_requested()) gave_up_ = grant.message();
    return grant.status();
  }
  if (*grant == Grant::Dropped) return Status::ok();
  // One buffer, written in place (bus/wire.h): the message without its ports, then each
  // port's packet with its payload's message as its data, so that an image's rows are copied
  // once, into the buffer, which is kept from frame to frame.
  graspflow_msgs::part_frame_t m = message(vision::make_header(frame.source_seq(), sender_, frame.provenance()));
  wire_.clear();
  bus::wire::append(m, wire_);
  bus::wire::set_last_int32(wire_, static_cast<int32_t>(link_.ports.size()));  // num_ports
  // The payloads' own headers carry the frame's number only: its record travels once, above.
  const graspflow_msgs::header_t inner = vision::make_header(frame.source_seq(), sender_);
  std::vector<const Packet*> packets;
  for (const CrossingPort& port : link_.ports) packets.push_back(frame.packet_optional(port.name));
  for (size_t k = 0; k < link_.ports.size(); ++k) {
    const CrossingPort& port = link_.ports[k];
    graspflow_msgs::port_packet_t p;
    p.port = port.name;
    p.size = 0;
    const Packet* packet = packets[k];
    if (packet && unread(port, packets)) {
      ++unread_;  // sent empty: the receiving part would skip every stage that reads it
      packet = nullptr;
    }
    const vision::PortCodec* codec = packet ? vision::find_port_codec(packet->type()) : nullptr;
    if (packet && !codec)  // plan_split checked the declared types; a port of type `any` could still
      return Status::error(port.name + ": no LCM message carries this frame's payload to part '" + link_.to + "'");
    if (codec) p.lcm_type = codec->lcm_type;
    bus::wire::append(p, wire_, false);
    const size_t data = wire_.size();
    if (codec) codec->encode(*packet, inner, end_.image_encoding, wire_);
    bus::wire::end_blob(wire_, data);
  }
  const auto size = static_cast<int>(wire_.size());
  if (!bus_->publish_raw(link_.channel, wire_.data(), static_cast<unsigned>(size)))
    return Status::error("LCM refused frame " + std::to_string(frame.source_seq()) + " for part '" + link_.to +
                         "' (" + mib(static_cast<uint64_t>(size)) + " on " + link_.channel + ")");
  ++sent_;
  bytes_ += static_cast<uint64_t>(size);
  return Status::ok();
}

Status PartSend::close() {
  if (!bus_) return Status::ok();
  // The end is said three times: a receiver that missed all three waits out its timeout and
  // fails, rather than end early with frames missing.
  for (int i = 0; i < 3; ++i) {
    publish_marker(true);
    std::this_thread::sleep_for(20ms);
  }
  credits_.reset();
  // A part gone is the run's failure, whatever its on_error: its frames did not go on.
  if (!gave_up_.empty())
    return Status::error(gave_up_ + " (" + std::to_string(not_sent_ + 1) + " frames not sent)");
  return Status::ok();
}

Clock::duration PartSend::tick_period() const {
  return std::chrono::duration_cast<Clock::duration>(std::min(std::chrono::duration<double>(end_.timeout_s / 4),
                                                              std::chrono::duration<double>(kProbeAfter)));
}

Status PartSend::tick() {
  if (bus_) publish_marker(false);
  return Status::ok();
}

std::string PartSend::report() const {
  std::string r = "sent " + std::to_string(sent_) + " frames (" + mib(bytes_) + ") to part '" + link_.to + "' on " +
                  link_.channel;
  char buf[64];
  std::snprintf(buf, sizeof buf, "; waited %.2f s for its grants", waited_s_);
  r += buf;
  if (probes_) r += ", probed " + std::to_string(probes_) + " times";
  if (unread_)
    r += "; " + std::to_string(unread_) + " payloads not sent, part '" + link_.to +
         "' skipping every stage that reads them on their frames";
  if (dropped_no_grant_) r += "; dropped " + std::to_string(dropped_no_grant_) + " frames it had not granted (real time)";
  return r;
}

// --- PartReceive ------------------------------------------------------------------------------

Contract PartReceive::contract_for(const std::vector<Link>& links) {
  std::string from;
  for (const Link& l : links) from += (from.empty() ? "" : ", ") + l.from;
  Contract c("part.receive", "Frames of this split graph from part(s) " + from + ", in frame order");
  std::set<std::string> named;
  for (const Link& l : links)
    for (const CrossingPort& p : l.ports)
      if (named.insert(p.name).second)
        c.outputs.push_back({p.name, p.type, false, "from part '" + l.from + "'"});
  return c;
}

Status PartReceive::open(const Params& params) {
  sender_ = "graspflow/" + end_.graph + "/" + end_.part + "/" + params.surroundings().stage;
  // Outputs in the contract's order (contract_for), each crossing port once.
  std::set<std::string> named;
  int next = 0;
  for (const Link& l : links_)
    for (const CrossingPort& p : l.ports)
      if (named.insert(p.name).second) output_of_[p.name] = {next++, vision::find_port_codec(p.type.index)};
  auto bus = bus::LcmBus::open(end_.url);
  if (!bus) return bus.status();
  bus_ = *bus;
  state_.resize(links_.size());
  for (size_t i = 0; i < links_.size(); ++i) {
    state_[i].link = &links_[i];
    state_[i].last_heard = Clock::now();
    LinkState* link = &state_[i];
    subscriptions_.push_back(bus_->subscribe_raw(
        links_[i].channel,
        [this, link](const lcm::ReceiveBuffer& buffer, const std::string& channel) {
          on_frame(*link, buffer, channel);
        }));
  }
  publish_grants();
  granting_ = std::thread([this] {
    std::unique_lock lock(mutex_);
    while (!closing_) {
      arrived_.wait_for(lock, kGrantEvery);
      if (closing_) break;
      lock.unlock();
      publish_grants();
      lock.lock();
    }
  });
  return Status::ok();
}

Status PartReceive::read(const uint8_t* data, size_t size, Arrived& out) {
  graspflow_msgs::part_frame_t& m = out.m;
  bus::wire::Reader r(data, size);
  r.hash<graspflow_msgs::part_frame_t>();
  r.nested(m.header);
  m.graph = r.string();
  m.from_part = r.string();
  m.to_part = r.string();
  m.session = r.int64();
  m.sent = r.int64();
  m.end = r.boolean();
  m.probe = r.boolean();
  m.num_ports = r.int32();
  if (m.num_ports < 0) return Status::refused("malformed", "does not decode as part_frame_t: ports of " +
                                                               std::to_string(m.num_ports));
  // Counted before they are read; within_limits() below counts them again, to no effect.
  if (Status s = bus::limits::count(static_cast<size_t>(m.num_ports), bus::kMaxPartPorts, "ports"); !s.is_ok())
    return s;
  for (int32_t i = 0; i < m.num_ports && r.ok(); ++i) {
    graspflow_msgs::port_packet_t p;
    p.port = r.string();
    p.lcm_type = r.string();
    p.size = r.int32();
    const uint8_t* at = r.blob(p.size);
    out.data.emplace_back(at ? static_cast<size_t>(at - data) : 0, static_cast<size_t>(std::max(p.size, 0)));
    m.ports.push_back(std::move(p));
  }
  if (Status s = r.finish(); !s.is_ok()) return s;
  if (Status s = bus::within_limits(m); !s.is_ok()) return s;  // the ports' data aside:
  for (const auto& [offset, n] : out.data)
    if (Status s = bus::limits::count(n, bus::kMaxImageBytes, "ports[].data"); !s.is_ok()) return s;
  return Status::ok();
}

void PartReceive::on_frame(LinkState& link, const lcm::ReceiveBuffer& buffer, const std::string& channel) {
  Arrived arrived;
  const auto* bytes = static_cast<const uint8_t*>(buffer.data);
  if (Status s = read(bytes, buffer.data_size, arrived); !s.is_ok()) {
    bus_->count_malformed(channel, s);
    return;
  }
  const graspflow_msgs::part_frame_t& m = arrived.m;
  if (m.graph != end_.graph || m.from_part != link.link->from || m.to_part != link.link->to) return;
  // Decoded before the lock, which process() waits on; LCM's buffer lives until we return.
  if (!m.end && !m.probe) decode_payloads(arrived, bytes);
  bool grant = false;
  {
    std::lock_guard lock(mutex_);
    if (link.session == 0) link.session = m.session;
    if (m.session != link.session) {
      ++link.from_other_run;
      return;
    }
    link.last_heard = Clock::now();
    const bool marker = m.end || m.probe;
    // A marker says how many frames went before it; a frame, its own place among them.
    const int64_t place = m.sent;
    if (place < link.expected_sent) {  // a frame again, or a marker that tells nothing new
      if (m.end) link.ended = true;
      arrived_.notify_all();
      return;
    }
    if (place > link.expected_sent) {  // frames lost on the way: granted again
      link.lost += static_cast<uint64_t>(place - link.expected_sent);
      link.accounted += place - link.expected_sent;
      grant = true;
    }
    link.expected_sent = marker ? place : place + 1;
    if (m.end) link.ended = true;
    if (!marker) {
      ++link.received;
      if (m.header.seq <= link.max_seq) {  // a sender numbers its frames in order: this is not
        ++link.out_of_order;
        ++link.accounted;
        grant = true;
      } else {
        const int64_t seq = m.header.seq;
        link.max_seq = seq;
        link.pending.emplace(seq, std::move(arrived));
      }
    }
    arrived_.notify_all();
  }
  if (grant) publish_grants();
}

void PartReceive::publish_grants() {
  std::vector<graspflow_msgs::part_credit_t> grants;
  {
    std::lock_guard lock(mutex_);
    for (const LinkState& l : state_) {
      graspflow_msgs::part_credit_t c;
      c.header = vision::make_header(0, sender_);
      c.graph = end_.graph;
      c.from_part = l.link->from;
      c.to_part = l.link->to;
      c.session = l.session;
      c.accounted = l.accounted;
      c.granted = l.accounted + end_.window;
      grants.push_back(std::move(c));
    }
  }
  for (size_t i = 0; i < grants.size(); ++i) bus_->publish(links_[i].credit_channel, grants[i]);
}

Status PartReceive::process(FrameContext& frame) {
  std::vector<Arrived> parts;
  {
    std::unique_lock lock(mutex_);
    for (;;) {
      if (!timed_out_.empty() || frame.stop_requested()) {
        frame.end_of_stream();
        return Status::ok();
      }
      // The head: the lowest frame number any link holds.
      int64_t head = -1;
      for (const LinkState& l : state_)
        if (!l.pending.empty() && (head < 0 || l.pending.begin()->first < head)) head = l.pending.begin()->first;
      if (head < 0 && std::all_of(state_.begin(), state_.end(), [](const LinkState& l) { return l.ended; })) {
        frame.end_of_stream();
        return Status::ok();
      }
      bool never = false;
      std::vector<const LinkState*> awaited;  // links that may still send the head
      for (const LinkState& l : state_) {
        if (head >= 0 && l.pending.count(head)) continue;
        // In frame order per link: a link past the head, or ended, will not send it.
        if (head >= 0 && (l.ended || l.max_seq > head)) never = true;
        else if (!l.ended) awaited.push_back(&l);
      }
      if (awaited.empty()) {
        for (LinkState& l : state_) {
          auto it = l.pending.find(head);
          if (it == l.pending.end()) continue;
          if (!never) parts.push_back(std::move(it->second));
          l.pending.erase(it);
          ++l.accounted;
        }
        if (!never) break;
        ++abandoned_;  // another part dropped or failed it: it cannot be completed here
        continue;
      }
      arrived_.wait_for(lock, 100ms);
      std::string silent;
      for (const LinkState* l : awaited)
        if (seconds(Clock::now() - l->last_heard) > end_.timeout_s)
          silent += (silent.empty() ? "part '" : ", part '") + l->link->from + "' on " + l->link->channel;
      if (!silent.empty()) {
        timed_out_ = "nothing from " + silent + " for " + std::to_string(static_cast<int>(end_.timeout_s)) +
                     " s, and no end: did its `graspflow run GRAPH --process NAME` stop early, or never start?";
        return Status::error(timed_out_);
      }
    }
  }
  ++taken_;
  publish_grants();
  return decode_into(frame, parts);
}

void PartReceive::decode_payloads(Arrived& frame, const uint8_t* bytes) const {
  const std::string from = "frame " + std::to_string(frame.m.header.seq) + " from part '" + frame.m.from_part + "': ";
  frame.payloads.resize(frame.m.ports.size());
  for (size_t k = 0; k < frame.m.ports.size() && frame.fault.empty(); ++k) {
    const graspflow_msgs::port_packet_t& port = frame.m.ports[k];
    auto out = output_of_.find(port.port);
    if (out == output_of_.end()) {
      frame.fault = from + "port '" + port.port + "', which this part does not read";
    } else if (port.size == 0) {
      continue;  // the frame carried nothing there
    } else if (port.lcm_type != out->second.codec->lcm_type) {
      frame.fault = from + port.port + " came as a " + port.lcm_type + ", not a " + out->second.codec->lcm_type;
    } else {
      const auto [offset, size] = frame.data[k];
      // Stamped as its frame in this part when process() hands it on.
      auto packet = out->second.codec->decode(bytes + offset, size, 0, Clock::time_point{});
      if (packet)
        frame.payloads[k] = std::move(*packet);
      else
        frame.fault = from + port.port + ": " + packet.message();
    }
  }
}

Status PartReceive::decode_into(FrameContext& frame, const std::vector<Arrived>& parts) {
  frame.set_capture_time(Clock::now());
  const int64_t seq = parts.front().m.header.seq;
  if (seq >= 0) frame.set_source_seq(static_cast<uint64_t>(seq));
  std::vector<Provenance> records;
  for (const Arrived& p : parts) records.push_back(bus::arrived_with(p.m.header));
  frame.continue_provenance(merged(std::move(records)));
  for (const Arrived& p : parts) {
    if (!p.fault.empty()) return Status::error(p.fault);
    for (size_t k = 0; k < p.m.ports.size(); ++k)
      if (!p.payloads[k].empty())
        frame.out_packet(output_of_.at(p.m.ports[k].port).index,
                         p.payloads[k].as_frame(frame.seq(), frame.capture_time()));
  }
  return Status::ok();
}

Status PartReceive::close() {
  if (!bus_) return Status::ok();  // never opened
  {
    std::lock_guard lock(mutex_);
    closing_ = true;
    arrived_.notify_all();
  }
  if (granting_.joinable()) granting_.join();
  subscriptions_.clear();
  // Cut short is the run's failure, whatever its on_error: the frames after did not come.
  if (!timed_out_.empty()) return Status::error(timed_out_);
  return Status::ok();
}

std::string PartReceive::report() const {
  std::lock_guard lock(mutex_);
  std::string r = "took " + std::to_string(taken_) + " frames in";
  for (const LinkState& l : state_) {
    r += "\nfrom part '" + l.link->from + "' on " + l.link->channel + ": received " + std::to_string(l.received) +
         ", lost on the way " + std::to_string(l.lost);
    if (l.out_of_order) r += ", out of order " + std::to_string(l.out_of_order);
    if (l.from_other_run) r += ", " + std::to_string(l.from_other_run) + " messages of another run ignored";
    r += l.ended ? ", ended" : ", no end received";
  }
  if (abandoned_) r += "\n" + std::to_string(abandoned_) + " frames came over some links but not all (dropped or failed in a part before): not run here";
  return r;
}

}  // namespace graspflow::split
