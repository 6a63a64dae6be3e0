// The two ends of a link between the parts of a split graph (split/plan.h), as stages that
// split/part_graph.h adds to each part's graph.
//
// PartSend (`part.send`, a serial sink, one per link out of a part) sends each frame's
// crossing ports as one graspflow_msgs.part_frame_t, every payload encoded as its port type's
// own message (stages/lcm_codec.h), a port that carried nothing sent empty (and so is a port
// whose every reader there would be skipped on this frame: CrossingPort::readers_skipped_by).
// It sends only frames the receiver has granted (part_credit_t): offline it waits for a grant, so that a
// slow receiver holds the sender back as a full queue holds back a stage; in real time it
// drops the frame instead and counts it. Waiting long, it sends a probe that tells the
// receiver how many it has sent (so that frames lost on the way are granted again). Between
// frames it beats a heartbeat, the same probe, every quarter of `timeout_s` (at most every 2 s):
// a part that computes long or waits on a slow camera is alive, and its receiver waits for it;
// a part that died falls silent, and its receiver's timeout says so.
//
// PartReceive (`part.receive`, the source of every part that does not run the graph's) takes
// the frames of every link into its part, matches them by frame number (header.seq, as the
// graph's source numbered the frame) and hands them on in frame order, each with the record
// of its stage calls so far (its provenance) and its number. It grants each link `window`
// frames beyond those it has taken in, counts what was lost on the way (gaps in the links'
// own count), what one link sent and another never will (a frame dropped or failed in the
// part before), and ends when every link has said it ended; a link silent for `timeout_s`
// without its end fails the run, naming the part and its channel.
#pragma once

#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "bus/bus.h"
#include "engine/stage.h"
#include "graspflow_msgs/part_credit_t.hpp"
#include "graspflow_msgs/part_frame_t.hpp"
#include "split/plan.h"

namespace graspflow::vision {
struct PortCodec;  // stages/lcm_codec.h
}

namespace graspflow::split {

/// What both ends of a link know besides the link itself (the graph's `split:` and `lcm:`).
struct LinkEnd {
  std::string graph;  ///< the whole graph's name, as in the channels
  std::string part;   ///< the part this process runs
  std::string url;    ///< LCM
  int window = 4;     ///< frames a receiver grants beyond those it has taken in
  double timeout_s = 60;
  std::string image_encoding = "bgr8";
  bool realtime = false;
};

class PartSend : public Stage {
 public:
  PartSend(Link link, LinkEnd end) : link_(std::move(link)), end_(std::move(end)) {}
  ~PartSend() override { credits_.reset(); }  // its handler uses this stage
  /// One optional input of any type per crossing port, named as the port ("capture.left").
  static Contract contract_for(const Link& link);

  Status open(const Params& params) override;
  Status process(FrameContext& frame) override;
  Status close() override;
  std::string report() const override;
  Clock::duration tick_period() const override;
  /// The heartbeat (the engine serialises it with process(), so it never interrupts a frame).
  Status tick() override;

 private:
  /// A message of this link numbered as the next frame sent, without ports.
  graspflow_msgs::part_frame_t message(graspflow_msgs::header_t header) const;
  void publish_marker(bool end);
  /// What became of a frame waiting to be sent: it may go, or (real time, no grant) it was
  /// dropped and counted.
  enum class Grant { Go, Dropped };
  /// Until the receiver grants the next frame (offline), or at once (real time); an error when
  /// the run stops or the receiver is silent past the timeout.
  Result<Grant> wait_for_grant(FrameContext& frame);
  /// Whether the port, carrying something on this frame (`packets`, per port of the link), need
  /// not cross: every reader on the other side would be skipped (CrossingPort::readers_skipped_by).
  static bool unread(const CrossingPort& port, const std::vector<const Packet*>& packets);

  Link link_;
  LinkEnd end_;
  std::shared_ptr<bus::LcmBus> bus_;
  bus::LcmBus::Subscription credits_;
  std::string sender_;
  int64_t session_ = 0;

  mutable std::mutex mutex_;
  std::condition_variable granted_changed_;
  int64_t granted_ = 0;  ///< the receiver's latest grant: frames numbered below it may go
  bool heard_receiver_ = false;

  // Serial: touched by one call at a time.
  int64_t sent_ = 0;
  uint64_t bytes_ = 0;
  uint64_t probes_ = 0;
  uint64_t dropped_no_grant_ = 0;
  uint64_t unread_ = 0;     ///< payloads sent empty: nothing there would have read them
  std::vector<uint8_t> wire_;  ///< the frame's message, encoded; kept, its memory used again
  double waited_s_ = 0;
  std::string gave_up_;     ///< why the receiver is taken for gone; later frames are not sent
  uint64_t not_sent_ = 0;   ///< frames passed over since
};

class PartReceive : public Stage {
 public:
  PartReceive(std::vector<Link> links, LinkEnd end) : links_(std::move(links)), end_(std::move(end)) {}
  ~PartReceive() override { (void)close(); }  // a run that failed to open another stage
  /// One output per crossing port into the part, named and typed as the producer's port.
  static Contract contract_for(const std::vector<Link>& links);

  Status open(const Params& params) override;
  Status process(FrameContext& frame) override;
  Status close() override;
  std::string report() const override;

 /// A part_frame_t as it came, read in place (bus/wire.h): its fields (the ports without their
  /// data), where each port's data lies in the message, and, once decoded, its payloads.
  struct Arrived {
    graspflow_msgs::part_frame_t m;
    std::vector<std::pair<size_t, size_t>> data;  ///< per port: its offset in the message, its size
    std::vector<Packet> payloads;                 ///< per port, decoded as it came; empty: nothing
    std::string fault;                            ///< why a payload did not decode: the frame fails
  };
  /// The message in `size` bytes at `data`, checked as bus::decode_message checks, the ports'
  /// data left where it lies; or why it is refused (as decode_message says it).
  static Status read(const uint8_t* data, size_t size, Arrived& out);

 private:
  struct LinkState {
    const Link* link = nullptr;
    int64_t session = 0;        ///< the sender's run, once a frame came
    int64_t expected_sent = 0;  ///< the next part_frame_t.sent looked for
    int64_t accounted = 0;      ///< taken in, abandoned or lost: what grants count from
    int64_t max_seq = -1;       ///< the highest frame number received
    bool ended = false;
    Clock::time_point last_heard;  ///< any message of this run: a frame, a probe, the end
    std::map<int64_t, Arrived> pending;  ///< by frame number
    // Counts for the report.
    uint64_t received = 0, lost = 0, from_other_run = 0, out_of_order = 0;
  };

  void on_frame(LinkState& link, const lcm::ReceiveBuffer& buffer, const std::string& channel);
  void publish_grants();
  Status decode_into(FrameContext& frame, const std::vector<Arrived>& parts);

  std::vector<Link> links_;
  LinkEnd end_;
  std::shared_ptr<bus::LcmBus> bus_;
  std::vector<bus::LcmBus::Subscription> subscriptions_;
  std::string sender_;
  struct Output {
    int index = -1;  ///< of the stage's outputs
    const vision::PortCodec* codec = nullptr;
  };
  std::map<std::string, Output> output_of_;  ///< by crossing port name
  /// The payloads of a frame that came (`bytes`, LCM's buffer), decoded into `frame`: each
  /// image's rows copied once, out of LCM's buffer into the image, on the bus's thread.
  void decode_payloads(Arrived& frame, const uint8_t* bytes) const;

  mutable std::mutex mutex_;
  std::condition_variable arrived_;
  std::vector<LinkState> state_;
  bool closing_ = false;
  std::thread granting_;  ///< sends the grants again twice a second

  // Touched by process() only (a source: one call at a time).
  uint64_t taken_ = 0;
  uint64_t abandoned_ = 0;
  std::string timed_out_;  ///< why the stream was cut short: the run fails at close()
};

}  // namespace graspflow::split
