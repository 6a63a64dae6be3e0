// A graph split over processes (issue 20, item 4): each part a real `graspflow run --process`,
// the links on LCM over loopback, and across two network namespaces joined by a veth pair.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "tests/lcm/processes.h"

namespace graspflow {
namespace {

using namespace std::chrono_literals;
using testing::Process;

class SplitProcesses : public testing::ScratchTest {
 protected:
  SplitProcesses() : ScratchTest("graspflow_split", 16 << 20) {}
  std::string shipped(const std::string& name) const { return std::string(GRASPFLOW_SOURCE_DIR) + "/graphs/" + name; }
  std::string at(const std::string& name) const { return (dir_ / name).string(); }

  /// `graspflow run GRAPH --process PART`, its stats in PART.json, its output in PART.log; `prefix`
  /// runs it inside something (`ip netns exec NS`).
  std::unique_ptr<Process> part(const std::string& graph, const std::string& name, const std::string& url,
                                std::vector<std::string> extra = {}, std::vector<std::string> prefix = {}) {
    std::vector<std::string> argv = prefix;
    for (std::string a : {std::string(GRASPFLOW_BIN), std::string("run"), graph, std::string("--process"), name,
                          std::string("--lcm-url"), url, std::string("--stats-json"), at(name + ".json")})
      argv.push_back(a);
    for (auto& e : extra) argv.push_back(e);
    return std::make_unique<Process>(argv, at(name + ".log"));
  }
  nlohmann::json stats(const std::string& name) const {
    std::ifstream in(at(name + ".json"));
    nlohmann::json j;
    if (in) in >> j;
    return j;
  }
  /// graphs/towel_corners.yaml on the flat towel (a corner in every view, so stereo and the
  /// grasps run on every frame), no pictures.
  std::string flat_towel_graph() {
    std::ifstream in(shipped("towel_corners.yaml"));
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::string capture =
        "{ type: capture.synthetic_towel, process: perception, params: { views: 16, step_deg: 12, grip: corner } }";
    EXPECT_NE(text.find(capture), std::string::npos) << "the shipped graph's capture line changed";
    text.replace(text.find(capture), capture.size(), "{ type: capture.flat_towel, process: perception, params: { views: 6 } }");
    const std::string path = at("flat.yaml");
    std::ofstream(path) << text;
    return path;
  }
  /// The towel graph split in two (perception, stereo) gives the grasps the whole graph gives.
  void expect_split_towel_matches_whole(const std::string& perception_url, const std::vector<std::string>& perception_in,
                                        const std::string& stereo_url, const std::vector<std::string>& stereo_in) {
    const std::string graph = flat_towel_graph();
    Process whole({GRASPFLOW_BIN, "run", graph, "--lcm-url", url_, "--set", "corners.debug_dir=", "--stats-json",
                   at("whole.json")},
                  at("whole.log"));
    ASSERT_EQ(whole.wait(240s), 0) << whole.log_text();
    auto stereo = part(graph, "stereo", stereo_url, {"--set", "corners.debug_dir="}, stereo_in);
    auto perception = part(graph, "perception", perception_url, {"--set", "corners.debug_dir="}, perception_in);
    ASSERT_EQ(perception->wait(240s), 0) << perception->log_text();
    ASSERT_EQ(stereo->wait(120s), 0) << stereo->log_text();
    const auto w = stats("whole"), p = stats("perception"), s = stats("stereo");
    EXPECT_EQ(w["frames_completed"], 6) << w.dump(1);
    EXPECT_EQ(p["frames_completed"], 6) << p.dump(1);
    EXPECT_EQ(s["frames_completed"], 6) << s.dump(1);
    // What the grasp stage found, frame by frame, is the same in one process and in two.
    ASSERT_TRUE(w["reports"].contains("planned_grasps")) << w.dump(1);
    EXPECT_EQ(s["reports"]["planned_grasps"], w["reports"]["planned_grasps"]);
    EXPECT_EQ(p["reports"]["found_corners"], w["reports"]["found_corners"]);
    const std::string received = s["reports"]["from:perception"].get<std::string>();
    EXPECT_NE(received.find("took 6 frames in"), std::string::npos) << received;
    EXPECT_NE(received.find("received 6, lost on the way 0"), std::string::npos) << received;
    const std::string sent = p["reports"]["to:stereo"].get<std::string>();
    EXPECT_NE(sent.find("sent 6 frames"), std::string::npos) << p.dump(1);
    // On a frame without a corner every stage of `stereo` is skipped, so the four ports that
    // carried something (the images, the rig, the mask) do not cross: they would not be read.
    const int without_corners = 6 - w["stages"]["corners"]["outputs_carried"]["corners"].get<int>();
    const std::string not_sent = std::to_string(4 * without_corners) + " payloads not sent";
    EXPECT_EQ(sent.find(not_sent) != std::string::npos, without_corners > 0) << sent;
    EXPECT_EQ(sent.find("payloads not sent") != std::string::npos, without_corners > 0) << sent;
  }
};

TEST_F(SplitProcesses, ThreePartsHandEveryFrameOnInOrderAndDropWhatFailedBefore) {
  const std::string graph = shipped("split_ticks.yaml");
  // The sink first, then the source, the middle last: the source waits for its grants.
  auto sink = part(graph, "sink", url_);
  auto source = part(graph, "source", url_);
  std::this_thread::sleep_for(300ms);
  auto work = part(graph, "work", url_);
  ASSERT_EQ(source->wait(120s), 0) << source->log_text();
  ASSERT_EQ(work->wait(60s), 0) << work->log_text();
  ASSERT_EQ(sink->wait(60s), 0) << sink->log_text();
  const auto src = stats("source"), mid = stats("work"), end = stats("sink");
  EXPECT_EQ(src["frames_completed"], 200) << src.dump(1);
  // Frame 5 fails in `work` (debug.fail_on), so it never reaches `sink`.
  EXPECT_EQ(mid["frames_completed"], 199) << mid.dump(1);
  EXPECT_EQ(mid["frames_failed"], 1) << mid.dump(1);
  // `sink` joins the source's tick with the work's: every frame's own, in frame order
  // (check_order's numbered_ticks fails any other), and frame 5 dropped there, said so.
  EXPECT_EQ(end["frames_completed"], 199) << end.dump(1);
  EXPECT_EQ(end["frames_failed"], 0) << sink->log_text();
  const std::string received = end["reports"]["from:source+work"].get<std::string>();
  EXPECT_NE(received.find("took 199 frames in"), std::string::npos) << received;
  EXPECT_NE(received.find("from part 'source' on GRASPFLOW_PART/split_ticks/source/sink: received 200, lost on the way 0"),
            std::string::npos)
      << received;
  EXPECT_NE(received.find("from part 'work' on GRASPFLOW_PART/split_ticks/work/sink: received 199, lost on the way 0"),
            std::string::npos)
      << received;
  EXPECT_NE(received.find("1 frames came over some links but not all"), std::string::npos) << received;
  EXPECT_NE(src["reports"]["to:work"].get<std::string>().find("sent 200 frames"), std::string::npos) << src.dump(1);
}

TEST_F(SplitProcesses, OfflineASlowPartHoldsBackThePartBeforeItAndNothingIsDropped) {
  const std::string graph = at("slow.yaml");
  std::ofstream(graph) << R"(
graph: slow_sink
pipeline: { depth: 2, workers: 2, mode: offline, on_error: stop }
split: { window: 2 }
stages:
  source: { type: debug.counter, process: fast, params: { frames: 40 } }
  slow:   { type: debug.busy, process: slow, in: { in: source.out }, params: { ms: 25, mode: sleep, serial: true } }
  check:  { type: debug.check_order, process: slow, in: { in: slow.out }, params: { consecutive: true, numbered_ticks: true } }
)";
  auto slow = part(graph, "slow", url_);
  auto fast = part(graph, "fast", url_);
  ASSERT_EQ(fast->wait(60s), 0) << fast->log_text();
  ASSERT_EQ(slow->wait(60s), 0) << slow->log_text();
  const auto f = stats("fast"), s = stats("slow");
  EXPECT_EQ(s["frames_completed"], 40) << s.dump(1);
  // Without the grants the counter's 40 frames would be sent at once; with them, the fast part
  // can be at most depth + window frames ahead of the slow one: it waits about 36 x 25 ms.
  const std::string sent = f["reports"]["to:slow"].get<std::string>();
  const double waited = std::stod(sent.substr(sent.find("waited ") + 7));
  EXPECT_GT(waited, 0.4) << sent;
  EXPECT_GT(f["wall_seconds"].get<double>(), 0.7) << f.dump(1);
  EXPECT_NE(s["reports"]["from:fast"].get<std::string>().find("received 40, lost on the way 0"), std::string::npos);
}

TEST_F(SplitProcesses, APartThatNeverStartsFailsTheOthersNamingIt) {
  const std::string graph = shipped("split_ticks.yaml");
  // `work` never runs: the sink gets the source's frames but never work's, and says so.
  auto sink = part(graph, "sink", url_, {"--set", "split.timeout_s=2"});
  auto source = part(graph, "source", url_, {"--set", "split.timeout_s=2"});
  EXPECT_EQ(sink->wait(60s), 1) << sink->log_text();
  EXPECT_EQ(source->wait(60s), 1) << source->log_text();
  EXPECT_NE(sink->log_text().find("nothing from part 'work' on GRASPFLOW_PART/split_ticks/work/sink for 2 s, and no end"),
            std::string::npos)
      << sink->log_text();
  EXPECT_NE(source->log_text().find("part 'work' has not answered for 2 s"), std::string::npos) << source->log_text();
}

TEST_F(SplitProcesses, TheTowelGraphSplitInTwoFindsWhatItFindsWhole) {
  expect_split_towel_matches_whole(url_, {}, url_, {});
}

/// Two network namespaces, each with one end of a veth pair, multicast routed over it.
class Namespaces {
 public:
  Namespaces() {
    const std::string id = std::to_string(getpid() % 100000);
    a_ = "gfA" + id;
    b_ = "gfB" + id;
    const std::string va = "gfa" + id, vb = "gfb" + id;
    const std::string script =
        "set -e; ip netns add " + a_ + "; ip netns add " + b_ + "; ip link add " + va + " type veth peer name " + vb +
        "; ip link set " + va + " netns " + a_ + "; ip link set " + vb + " netns " + b_ + "; for p in '" + a_ + " " +
        va + " 10.231.7.1' '" + b_ + " " + vb + " 10.231.7.2'; do set -- $p; ip -n $1 link set lo up; ip -n $1 addr "
        "add $3/24 dev $2; ip -n $1 link set $2 up multicast on; ip -n $1 route add 224.0.0.0/4 dev $2; done";
    ok_ = std::system(("( " + script + " ) >/dev/null 2>&1").c_str()) == 0;
  }
  ~Namespaces() { std::system(("ip netns del " + a_ + " 2>/dev/null; ip netns del " + b_ + " 2>/dev/null").c_str()); }
  bool ok() const { return ok_; }
  std::vector<std::string> in_a() const { return {"ip", "netns", "exec", a_}; }
  std::vector<std::string> in_b() const { return {"ip", "netns", "exec", b_}; }

 private:
  std::string a_, b_;
  bool ok_ = false;
};

TEST_F(SplitProcesses, TwoNetworkNamespacesJoinedByAVethPair) {
  Namespaces hosts;
  if (!hosts.ok()) GTEST_SKIP() << "cannot make network namespaces here (needs root and CAP_NET_ADMIN)";
  // ttl=1: the links' messages leave each namespace over the veth pair, as between two hosts.
  const std::string url = "udpm://239.255.76.67:" + std::to_string(20000 + getpid() % 30000) +
                          "?ttl=1&recv_buf_size=" + std::to_string(16 << 20);
  expect_split_towel_matches_whole(url, hosts.in_a(), url, hosts.in_b());
}

}  // namespace
}  // namespace graspflow
