// A graph split over processes, inside one process: the plan (which part runs what, which
// ports cross), each part's graph, the port codecs both ways, and the links' protocol with
// every part a Scheduler of its own on memq:// (tests/lcm/split_test.cc runs them as processes).
#include <gtest/gtest.h>

#include <atomic>
#include <fstream>
#include <thread>

#include <opencv2/imgproc.hpp>

#include "bus/bus.h"
#include "engine/graph.h"
#include "graspflow_msgs/part_credit_t.hpp"
#include "graspflow_msgs/tick_t.hpp"
#include "engine/registry.h"
#include "engine/scheduler.h"
#include "split/part_graph.h"
#include "stages/lcm_codec.h"

namespace graspflow {
namespace {

std::string shipped(const std::string& name) { return std::string(GRASPFLOW_SOURCE_DIR) + "/graphs/" + name; }

Graph load(const std::string& path, Overrides overrides = {}) {
  Diagnostics diags;
  auto g = load_graph(path, overrides, StageRegistry::global(), diags);
  EXPECT_TRUE(g) << diags.str();
  return g ? std::move(*g) : Graph{};
}

std::optional<Graph> parse(const std::string& text, Diagnostics& diags) {
  GraphFile file = parse_graph_text(text, "test.yaml", diags);
  if (!diags.empty()) return std::nullopt;
  return build_graph(file, StageRegistry::global(), diags);
}

TEST(SplitPlan, PlacesEachStageAndFindsTheCrossingPortsOncePerReceivingPart) {
  const Graph g = load(shipped("split_ticks.yaml"));
  Diagnostics diags;
  const auto plan = split::plan_of(g, diags);
  ASSERT_TRUE(plan) << diags.str();
  EXPECT_EQ(plan->parts, (std::vector<std::string>{"source", "work", "sink"}));
  ASSERT_EQ(plan->links.size(), 3u);
  EXPECT_EQ(plan->links[0].from + ">" + plan->links[0].to, "source>work");
  EXPECT_EQ(plan->links[1].from + ">" + plan->links[1].to, "source>sink");
  EXPECT_EQ(plan->links[2].from + ">" + plan->links[2].to, "work>sink");
  // source.out feeds work in `work` and join in `sink`: it crosses once on each link.
  ASSERT_EQ(plan->links[0].ports.size(), 1u);
  EXPECT_EQ(plan->links[0].ports[0].name, "source.out");
  EXPECT_EQ(plan->links[2].ports[0].name, "fault.out");
  EXPECT_EQ(plan->links[2].channel, "GRASPFLOW_PART/split_ticks/work/sink");
  EXPECT_EQ(plan->links[2].credit_channel, "GRASPFLOW_PART/split_ticks/work/sink/credit");

  // The towel graph: five ports cross from perception to stereo, each once, though
  // capture.left and capture.rig feed three stages there.
  const Graph towel = load(shipped("towel_corners.yaml"));
  const auto towel_plan = split::plan_of(towel, diags);
  ASSERT_TRUE(towel_plan) << diags.str();
  EXPECT_EQ(towel_plan->parts, (std::vector<std::string>{"perception", "stereo"}));
  ASSERT_EQ(towel_plan->links.size(), 1u);
  std::vector<std::string> names;
  for (const auto& p : towel_plan->links[0].ports) names.push_back(p.name + ":" + p.type.name);
  EXPECT_EQ(names, (std::vector<std::string>{"capture.left:image", "capture.right:image", "capture.rig:stereo_rig",
                                             "segment.foreground:foreground", "corners.corners:corners2d"}));
}

// A port crosses only on frames on which some stage of the receiving part would read it:
// the towel graph's `stereo` part runs nothing on a frame without a corner.
TEST(SplitPlan, APortWhoseReadersAFrameWouldSkipThereNeedNotCrossOnIt) {
  const auto ports_of = [](const std::string& text) {
    Diagnostics diags;
    auto g = parse(text, diags);
    EXPECT_TRUE(g) << diags.str();
    const auto plan = split::plan_of(*g, diags);
    EXPECT_TRUE(plan) << diags.str();
    return plan->links.at(0).ports;
  };
  std::ifstream in(shipped("towel_corners.yaml"));
  const std::string towel((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // stereo.sgbm needs both images, the rig and the corners (ports 0, 1, 2 and 4 of the link),
  // and localize and grasp need what it makes: any of the four empty skips all three.
  const std::vector<std::vector<int>> by_corners = {{0, 1, 2, 4}};
  for (const auto& p : ports_of(towel)) EXPECT_EQ(p.readers_skipped_by, by_corners) << p.name;

  // A reader that runs on every frame (a report's input is optional) needs capture.right always;
  // one that reads capture.left in a window needs every frame's.
  const auto more = ports_of(towel + R"(
  seen: { type: report.results, process: stereo, in: { in: capture.right } }
  flow_there:
    type: flow.dis
    process: stereo
    in: { image: { from: capture.left, window: 2 }, foreground: { from: segment.foreground, window: 2 } }
)");
  ASSERT_EQ(more.size(), 5u);
  EXPECT_TRUE(more[0].readers_skipped_by.empty()) << "capture.left, read in a window";
  EXPECT_TRUE(more[1].readers_skipped_by.empty()) << "capture.right, read by a report";
  EXPECT_EQ(more[2].readers_skipped_by, by_corners) << "capture.rig";
  EXPECT_TRUE(more[3].readers_skipped_by.empty()) << "segment.foreground, read in a window";
}

TEST(SplitPlan, AGraphWhoseStagesNameNoProcessIsOnePart) {
  const Graph g = load(shipped("busy_chain.yaml"));
  Diagnostics diags;
  const auto plan = split::plan_of(g, diags);
  ASSERT_TRUE(plan) << diags.str();
  EXPECT_FALSE(plan->is_split());
  EXPECT_EQ(plan->parts, std::vector<std::string>{"main"});
}

TEST(SplitPlan, APortTypeNoMessageCarriesBackCannotCrossAndTheErrorSaysWhere) {
  Diagnostics diags;
  GraphFile file = read_graph_file(shipped("towel_corners.yaml"), diags);
  ASSERT_TRUE(diags.empty()) << diags.str();
  for (StageSpec& s : file.stages)
    if (s.name == "border") s.process.text = "stereo";  // it reads flow.flow, which has no message
  auto g = build_graph(file, StageRegistry::global(), diags);
  ASSERT_TRUE(g) << diags.str();
  EXPECT_FALSE(split::plan_of(*g, diags));
  const std::string text = diags.str();
  EXPECT_NE(text.find("towel_corners.yaml:"), std::string::npos) << text;
  EXPECT_NE(text.find("stage 'border' (part 'stereo') reads flow.flow from part 'perception', but a flow cannot "
                      "cross between processes"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("types that can: image, stereo_rig, frame_info, foreground, corners2d"), std::string::npos) << text;
}

TEST(SplitPlan, PartsThatFeedEachOtherBackAreRefused) {
  Diagnostics diags;
  auto g = parse(R"(
graph: loop
stages:
  a: { type: debug.counter, process: one, params: { frames: 3 } }
  b: { type: debug.busy, process: two, in: { in: a.out } }
  c: { type: debug.busy, process: one, in: { in: b.out } }
)",
                 diags);
  ASSERT_TRUE(g) << diags.str();
  EXPECT_FALSE(split::plan_of(*g, diags));
  EXPECT_NE(diags.str().find("test.yaml:5:"), std::string::npos) << diags.str();
  EXPECT_NE(diags.str().find("stage 'b': part 'two' reads a.out->b.in from part 'one', which is fed, directly or not, "
                             "by 'two'"),
            std::string::npos)
      << diags.str();
}

TEST(SplitPlan, AProcessNameThatCannotBeAChannelIsRefusedWhereItIsWritten) {
  Diagnostics diags;
  EXPECT_FALSE(parse(R"(
graph: bad
stages:
  a: { type: debug.counter, process: "one/two", params: { frames: 3 } }
)",
                     diags));
  EXPECT_NE(diags.str().find("test.yaml:4:"), std::string::npos) << diags.str();
  EXPECT_NE(diags.str().find("process 'one/two': a process is named by letters, digits, '_' and '-'"),
            std::string::npos)
      << diags.str();
}

TEST(PartGraph, HasItsReceiverInFrontItsStagesAndASenderPerPartBehind) {
  const Graph g = load(shipped("split_ticks.yaml"));
  Diagnostics diags;
  const auto plan = split::plan_of(g, diags);
  ASSERT_TRUE(plan);
  const auto work = split::part_graph(g, *plan, "work", diags);
  ASSERT_TRUE(work) << diags.str();
  std::vector<std::string> names;
  for (const auto& s : work->stages) names.push_back(s.name + "=" + s.type->contract.type);
  EXPECT_EQ(names, (std::vector<std::string>{"from:source=part.receive", "work=debug.busy", "fault=debug.fail_on",
                                             "to:sink=part.send"}));
  EXPECT_EQ(work->source, 0);
  EXPECT_EQ(work->name, "split_ticks/work");
  std::vector<std::string> edges;
  for (const auto& e : work->edges) edges.push_back(e.name);
  EXPECT_EQ(edges, (std::vector<std::string>{"source.out->work.in", "work.out->fault.in", "fault.out->to:sink"}));
  EXPECT_EQ(work->stages[3].concurrency, Concurrency::Serial) << "a link sends in frame order";

  // The part with the source keeps it; `sink` reads from two parts through one receiver.
  const auto source = split::part_graph(g, *plan, "source", diags);
  ASSERT_TRUE(source);
  EXPECT_EQ(source->stages[source->source].name, "source");
  const auto sink = split::part_graph(g, *plan, "sink", diags);
  ASSERT_TRUE(sink);
  EXPECT_EQ(sink->stages[0].name, "from:source+work");
  EXPECT_EQ(sink->stages[0].type->contract.outputs.size(), 2u);

  EXPECT_FALSE(split::part_graph(g, *plan, "nowhere", diags));
  EXPECT_NE(diags.str().find("--process nowhere: graph 'split_ticks' has no such part (its parts: source, work, sink)"),
            std::string::npos)
      << diags.str();
}

TEST(PortCodec, EveryTypeThatCrossesComesBackAsItWent) {
  const auto round_trip = [](const Packet& p, const std::string& encoding) {
    const vision::PortCodec* codec = vision::find_port_codec(p.type());
    EXPECT_TRUE(codec && codec->decode);
    std::vector<uint8_t> bytes;
    codec->encode(p, vision::make_header(7, "t"), encoding, bytes);
    auto back = codec->decode(bytes.data(), bytes.size(), 7, Clock::now());
    EXPECT_TRUE(back) << back.message();
    return *back;
  };
  const auto now = Clock::now();
  vision::StereoRig rig;
  rig.size = {640, 480};
  rig.focal_px = 512.5;
  rig.cx = 320.25;
  rig.cy = 240.5;
  rig.baseline_m = 0.12;
  rig.set_q_from_geometry();
  const auto rig_back = round_trip(Packet::make(rig, 7, now), "bgr8").get<vision::StereoRig>();
  EXPECT_EQ(rig_back.size, rig.size);
  EXPECT_EQ(rig_back.focal_px, rig.focal_px);
  EXPECT_EQ(cv::norm(rig_back.Q, rig.Q, cv::NORM_INF), 0);

  vision::Foreground f;
  f.mask = cv::Mat::zeros(48, 64, CV_8U);
  cv::rectangle(f.mask, cv::Rect(10, 5, 20, 30), 255, cv::FILLED);
  f.box = {10, 5, 20, 30};
  f.share = 600.0 / (48 * 64);
  f.confidence = 0.75;
  f.edges.push_back({{10, 5}, {1, 0}, {0, 1}});
  for (const std::string enc : {"bgr8", "png"}) {  // raw rows beside raw images, PNG otherwise
    const auto back = round_trip(Packet::make(f, 7, now), enc).get<vision::Foreground>();
    EXPECT_EQ(cv::norm(back.mask, f.mask, cv::NORM_INF), 0) << enc;
    EXPECT_EQ(back.box, f.box);
    EXPECT_EQ(back.share, f.share);
    EXPECT_EQ(back.confidence, f.confidence);
    ASSERT_EQ(back.edges.size(), 1u);
    EXPECT_EQ(back.edges[0].inward, f.edges[0].inward);
  }

  vision::FrameInfo info;
  info.index = 12;
  info.has_rotation = true;
  info.rotation_deg = 144;
  info.grips = {{3.5f, 4.5f}};
  const auto info_back = round_trip(Packet::make(info, 7, now), "bgr8").get<vision::FrameInfo>();
  EXPECT_EQ(info_back.index, 12);
  EXPECT_EQ(info_back.rotation_deg, 144);
  EXPECT_EQ(info_back.grips, info.grips);

  vision::GraspCandidates grasps(1);
  grasps[0].position = {0.1, 0.2, 1.0};
  grasps[0].arm = "left";
  grasps[0].feasible = true;
  grasps[0].rejected_because = "";
  grasps[0].corner = 2;
  const auto grasps_back = round_trip(Packet::make(grasps, 7, now), "bgr8").get<vision::GraspCandidates>();
  ASSERT_EQ(grasps_back.size(), 1u);
  EXPECT_EQ(grasps_back[0].position, grasps[0].position);
  EXPECT_EQ(grasps_back[0].arm, "left");
  EXPECT_EQ(grasps_back[0].corner, 2);

  EXPECT_EQ(round_trip(Packet::make(debug::Tick{41}, 7, now), "bgr8").get<debug::Tick>().value, 41u);
  // A foreground whose mask is shorter than it says is refused, not read past its end.
  const vision::PortCodec* codec = vision::find_port_codec(typeid(vision::Foreground));
  auto m = vision::to_message(f, vision::make_header(7, "t"), "mono8");
  m.mask.pop_back();
  m.mask_size = static_cast<int32_t>(m.mask.size());
  std::vector<uint8_t> bytes(static_cast<size_t>(m.getEncodedSize()));
  m.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  const auto short_mask = codec->decode(bytes.data(), bytes.size(), 7, now);
  ASSERT_FALSE(short_mask);
  EXPECT_NE(short_mask.message().find("a mono8 mask of 64x48 px carries 3071 bytes"), std::string::npos)
      << short_mask.message();
}

/// Every part of split_ticks.yaml a Scheduler on a thread of its own, the links on memq://.
TEST(SplitLink, ThreePartsInOneProcessHandEveryFrameOnInFrameOrder) {
  Overrides overrides;
  overrides.sets = {"lcm.url=memq://", "source.frames=60"};
  const Graph whole = load(shipped("split_ticks.yaml"), overrides);
  Diagnostics diags;
  const auto plan = split::plan_of(whole, diags);
  ASSERT_TRUE(plan);
  std::vector<Graph> parts;
  for (const auto& name : plan->parts) {
    auto part = split::part_graph(whole, *plan, name, diags);
    ASSERT_TRUE(part) << diags.str();
    parts.push_back(std::move(*part));
  }
  std::vector<RunResult> results(parts.size());
  std::vector<std::thread> runs;
  for (size_t i = 0; i < parts.size(); ++i)
    runs.emplace_back([&, i] {
      Scheduler scheduler(parts[i], {});
      results[i] = scheduler.run();
    });
  for (auto& t : runs) t.join();
  for (size_t i = 0; i < parts.size(); ++i) ASSERT_TRUE(results[i].status.is_ok()) << results[i].status.message();
  EXPECT_EQ(results[0].stats.frames_completed, 60u);
  EXPECT_EQ(results[1].stats.frames_failed, 1u) << "frame 5 fails in `work`";
  // `sink` joins the two links' ticks of each frame (numbered_ticks: each its own frame's).
  EXPECT_EQ(results[2].stats.frames_completed, 59u);
  EXPECT_EQ(results[2].stats.frames_failed, 0u);
  std::string received;
  for (const auto& [stage, text] : results[2].reports)
    if (stage == "from:source+work") received = text;
  EXPECT_NE(received.find("took 59 frames in"), std::string::npos) << received;
  EXPECT_NE(received.find("1 frames came over some links but not all"), std::string::npos) << received;
}

/// The count a report line gives before `what` ("sent 12 frames" -> 12), or -1.
long count_before(const std::string& report, const std::string& what) {
  const size_t at = report.find(what);
  if (at == std::string::npos) return -1;
  size_t start = report.rfind(' ', at - 2);
  return std::stol(report.substr(start + 1, at - start - 1));
}

// A part whose frames come slower than the links' timeout (a slow camera) beats a heartbeat
// between them: its receiver waits for every frame instead of failing the run as silent; and
// when the sending part is gone (never started here), the receiver's timeout still says so.
TEST(SplitLink, ASenderBetweenSlowFramesBeatsAHeartbeatAndIsWaitedFor) {
  Diagnostics diags;
  GraphFile file = parse_graph_text(R"(
graph: slow_source
pipeline: { depth: 2, workers: 1, mode: offline, on_error: stop }
lcm: { url: "memq://" }
split: { timeout_s: 0.4 }
stages:
  source: { type: debug.counter, process: camera, params: { frames: 3, rate: 1.25 } }
  check:  { type: debug.check_order, process: after, in: { in: source.out } }
)",
                                    "slow_source.yaml", diags);
  auto whole = build_graph(file, StageRegistry::global(), diags);
  ASSERT_TRUE(whole) << diags.str();
  const auto plan = split::plan_of(*whole, diags);
  ASSERT_TRUE(plan) << diags.str();
  auto camera = split::part_graph(*whole, *plan, "camera", diags);
  auto after = split::part_graph(*whole, *plan, "after", diags);
  ASSERT_TRUE(camera && after) << diags.str();
  RunResult camera_result, after_result;
  std::thread after_run([&] {
    Scheduler scheduler(*after, {});
    after_result = scheduler.run();
  });
  {
    Scheduler scheduler(*camera, {});  // 0.8 s between frames, twice the timeout
    camera_result = scheduler.run();
  }
  after_run.join();
  ASSERT_TRUE(camera_result.status.is_ok()) << camera_result.status.message();
  ASSERT_TRUE(after_result.status.is_ok()) << after_result.status.message();
  EXPECT_EQ(after_result.stats.frames_completed, 3u);

  Scheduler alone(*after, {});  // no sender at all: silent past the timeout
  const RunResult silent = alone.run();
  EXPECT_FALSE(silent.status.is_ok());
  EXPECT_NE(silent.status.message().find("nothing from part 'camera'"), std::string::npos) << silent.status.message();
}

// What comes over a link is read as a driver reads its commands: a packet that is no
// part_frame_t is counted and passed over, and a frame whose payload does not decode fails
// that frame, naming it and the port, after the frames before it went through.
TEST(SplitLink, AFrameWhosePayloadDoesNotDecodeFailsNamingThePortAndGarbageIsCounted) {
  Diagnostics diags;
  GraphFile file = parse_graph_text(R"(
graph: bad_payload
pipeline: { depth: 2, workers: 1, mode: offline, on_error: stop }
lcm: { url: "memq://" }
split: { timeout_s: 5 }
stages:
  source: { type: debug.counter, process: camera, params: { frames: 3 } }
  check:  { type: debug.check_order, process: after, in: { in: source.out } }
)",
                                    "bad_payload.yaml", diags);
  auto whole = build_graph(file, StageRegistry::global(), diags);
  ASSERT_TRUE(whole) << diags.str();
  const auto plan = split::plan_of(*whole, diags);
  ASSERT_TRUE(plan) << diags.str();
  auto after = split::part_graph(*whole, *plan, "after", diags);
  ASSERT_TRUE(after) << diags.str();
  const split::Link& link = plan->links.at(0);
  auto bus = bus::LcmBus::open("memq://");  // the part's own bus: memq:// is one per process
  ASSERT_TRUE(bus);
  std::atomic<bool> granted{false};
  auto grants = (*bus)->subscribe<graspflow_msgs::part_credit_t>(
      link.credit_channel, [&](const graspflow_msgs::part_credit_t&, const bus::LcmBus::Received&) { granted = true; });
  RunResult result;
  std::thread run([&] {
    Scheduler scheduler(*after, {});
    result = scheduler.run();
  });
  while (!granted) std::this_thread::sleep_for(std::chrono::milliseconds(5));  // it listens

  const auto frame = [&](int64_t n, bool end, bool cut_payload) {
    graspflow_msgs::part_frame_t m;
    m.header = vision::make_header(end ? 0 : static_cast<uint64_t>(n), "test");
    m.graph = "bad_payload";
    m.from_part = "camera";
    m.to_part = "after";
    m.session = 77;
    m.sent = n;
    m.end = end;
    m.probe = false;
    if (!end) {
      graspflow_msgs::port_packet_t p;
      p.port = "source.out";
      p.lcm_type = "graspflow_msgs.tick_t";
      graspflow_msgs::tick_t t;
      t.header = vision::make_header(static_cast<uint64_t>(n), "test");
      t.value = n;
      p.data.resize(static_cast<size_t>(t.getEncodedSize()));
      t.encode(p.data.data(), 0, static_cast<int>(p.data.size()));
      if (cut_payload) p.data.pop_back();
      p.size = static_cast<int32_t>(p.data.size());
      m.ports.push_back(p);
    }
    m.num_ports = static_cast<int32_t>(m.ports.size());
    (*bus)->publish(link.channel, m);
  };
  frame(0, false, false);
  const uint8_t garbage[] = {1, 2, 3, 4, 5, 6, 7, 8, 9};
  (*bus)->publish_raw(link.channel, garbage, sizeof garbage);
  frame(1, false, true);
  frame(2, false, false);
  frame(3, true, false);
  run.join();
  EXPECT_FALSE(result.status.is_ok());
  EXPECT_NE(result.status.message().find("failed on frame 1: frame 1 from part 'camera': source.out: not a tick_t: "
                                         "malformed"),
            std::string::npos)
      << result.status.message();
  EXPECT_EQ(result.stats.frames_completed, 1u) << "frame 0, before it";
  EXPECT_EQ((*bus)->malformed()[link.channel]["malformed"], 1u);
}

// In real time a sender does not wait for a grant: frames its receiver has not granted are
// dropped at the sender and counted. Here the receiving part starts 0.2 s after the sending
// one, whose source makes 200 frames a second: the frames before its first grant (some 40)
// cannot go. Every frame is accounted for (sent, dropped unsent, or dropped by the sending
// part's engine), and what went arrived, none lost, in order.
TEST(SplitLink, InRealTimeASenderWithoutAGrantDropsTheFrameAndCountsIt) {
  Diagnostics diags;
  GraphFile file = parse_graph_text(R"(
graph: rt
pipeline: { depth: 2, workers: 2, mode: realtime, on_error: stop }
lcm: { url: "memq://" }
split: { window: 1, timeout_s: 5 }
stages:
  source: { type: debug.counter, process: fast, params: { frames: 100, rate: 200 } }
  slow:   { type: debug.busy, process: slow, in: { in: source.out }, params: { ms: 10, mode: sleep, serial: true } }
  check:  { type: debug.check_order, process: slow, in: { in: slow.out }, params: { numbered_ticks: true } }
)",
                                    "rt.yaml", diags);
  auto whole = build_graph(file, StageRegistry::global(), diags);
  ASSERT_TRUE(whole) << diags.str();
  const auto plan = split::plan_of(*whole, diags);
  ASSERT_TRUE(plan) << diags.str();
  auto fast = split::part_graph(*whole, *plan, "fast", diags);
  auto slow = split::part_graph(*whole, *plan, "slow", diags);
  ASSERT_TRUE(fast && slow) << diags.str();
  RunResult fast_result, slow_result;
  std::thread fast_run([&] {
    Scheduler scheduler(*fast, {});
    fast_result = scheduler.run();
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // no receiver yet: no grant
  {
    Scheduler scheduler(*slow, {});
    slow_result = scheduler.run();
  }
  fast_run.join();
  ASSERT_TRUE(fast_result.status.is_ok()) << fast_result.status.message();
  ASSERT_TRUE(slow_result.status.is_ok()) << slow_result.status.message();
  std::string sent, received;
  for (const auto& [stage, text] : fast_result.reports)
    if (stage == "to:slow") sent = text;
  for (const auto& [stage, text] : slow_result.reports)
    if (stage == "from:fast") received = text;
  const long went = count_before(sent, "frames (");
  const long dropped = count_before(sent, "frames it had not granted");
  EXPECT_GE(dropped, 25) << sent;
  EXPECT_GT(went, 0) << sent;
  EXPECT_EQ(went + dropped + static_cast<long>(fast_result.stats.frames_dropped()), 100) << sent;
  // What went arrived, none lost, in order (check_order), each with its own tick.
  EXPECT_NE(received.find("received " + std::to_string(went) + ", lost on the way 0"), std::string::npos) << received;
  EXPECT_EQ(slow_result.stats.frames_admitted, static_cast<uint64_t>(went));
  EXPECT_EQ(slow_result.stats.frames_failed, 0u);
}

}  // namespace
}  // namespace graspflow
