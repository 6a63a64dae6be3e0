// graspflow-world: the simulated robot cell as its own process (docs/world.md). It moves its
// two grippers only where the arm and gripper drivers say their tools are (their signed
// status), steps the cloth, and publishes its cameras' images, its ground truth and its status
// over LCM. Nothing else moves anything in it: the same graphs would drive a real robot with
// the drivers' backends swapped.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <mutex>
#include <optional>
#include <thread>

#include <CLI/CLI.hpp>
#include <opencv2/imgcodecs.hpp>

#include "bus/bus.h"
#include "bus/provenance.h"
#include "bus/signed_screen.h"
#include "drivers/common/activity_trace.h"
#include "drivers/common/guard.h"
#include "drivers/common/runtime.h"
#include "engine/allocator.h"
#include "graspflow_msgs/arm_status_t.hpp"
#include "graspflow_msgs/gripper_status_t.hpp"
#include "graspflow_msgs/world_request_t.hpp"
#include "graspflow_msgs/world_status_t.hpp"
#include "sim/catalogue.h"
#include "world/cell.h"
#include "world/messages.h"

using namespace graspflow;
using namespace graspflow::world;

namespace {

using Clock = std::chrono::steady_clock;
const char* const kSender = "graspflow-world";

struct Options {
  std::string url = bus::kDefaultUrl;
  std::string key_file;
  std::string prefix = "WORLD";
  std::string scene = "pile";
  int towels = 1;
  uint64_t seed = 1;
  int resolution = 30;
  uint64_t towel_seed = 0;
  double crumple = 0.6;
  std::array<std::string, 2> arm{"GRASPFLOW_LEFT_ARM", "GRASPFLOW_RIGHT_ARM"};
  std::array<std::string, 2> gripper{"GRASPFLOW_LEFT_GRIPPER", "GRASPFLOW_RIGHT_GRIPPER"};
  double status_hz = 10;
  double truth_hz = 10;
  std::string stream;  // a camera published at stream_hz without being asked
  double stream_hz = 1;
  std::string encoding = "bgr8";
  double image_scale = 1;
  double max_age_s = 0.5;
  std::string snapshot;
  std::string trace;  // a slice per picture rendered, written at exit
};

// What the drivers last said of one gripper's tool, once screened.
struct ToolReport {
  std::optional<ToolPose> pose;
  std::optional<double> opening;
};

class World {
 public:
  World(const Options& o, CellSpec spec, std::shared_ptr<bus::LcmBus> bus, const bus::CommandKey& key)
      : o_(o), cell_(spec), bus_(std::move(bus)), boot_id_(drivers::random_boot_id()) {
    for (int g = 0; g < 2; ++g) {
      arm_screens_[g].emplace(key, bus::Freshness{o.max_age_s, 0.05});
      gripper_screens_[g].emplace(key, bus::Freshness{o.max_age_s, 0.05});
      subs_.push_back(bus_->subscribe<graspflow_msgs::arm_status_t>(
          o.arm[g] + "_STATUS", [this, g](const graspflow_msgs::arm_status_t& m, const bus::LcmBus::Received&) {
            std::lock_guard lock(mutex_);
            if (!believe(*arm_screens_[g], m)) return;
            reports_[g].pose = ToolPose{{m.position[0], m.position[1], m.position[2]}, {m.rpy[0], m.rpy[1], m.rpy[2]}};
          }));
      subs_.push_back(bus_->subscribe<graspflow_msgs::gripper_status_t>(
          o.gripper[g] + "_STATUS", [this, g](const graspflow_msgs::gripper_status_t& m, const bus::LcmBus::Received&) {
            std::lock_guard lock(mutex_);
            if (!believe(*gripper_screens_[g], m)) return;
            reports_[g].opening = m.width_m;
          }));
    }
    subs_.push_back(bus_->subscribe<graspflow_msgs::world_request_t>(
        o.prefix + "_REQUEST", [this](const graspflow_msgs::world_request_t& m, const bus::LcmBus::Received&) {
          std::lock_guard lock(mutex_);
          if (requests_.size() < 64) requests_.push_back(m);  // more waiting than that: a flood, dropped
          else ++requests_dropped_;
        }));
  }

  /// Writes --trace's file; false when it cannot be written.
  bool write_trace(const std::string& path) { return trace_.write(path); }

  void run() {
    const double dt = cell_.spec().physics.time_step_s;
    const sim::TowelSpec& towel = cell_.spec().towel;
    std::fprintf(stderr, "%s: scene %s, %d towel(s) of %.2f x %.2f m, seed %llu, boot %lld; status on %s_STATUS, truth on "
                 "%s_TRUTH\n", kSender, o_.scene.c_str(), cell_.physics().cloths(), towel.width_m, towel.length_m,
                 static_cast<unsigned long long>(o_.seed), static_cast<long long>(boot_id_), o_.prefix.c_str(),
                 o_.prefix.c_str());
    publish_status("started");
    drivers::Every status_due(o_.status_hz), truth_due(o_.truth_hz), stream_due(o_.stream_hz);
    // Locked to the wall clock: the drivers move their tools in wall time.
    auto anchor_wall = Clock::now();
    double anchor_sim = cell_.simulated_s();
    double last_status_sim = cell_.simulated_s();
    auto last_status_wall = Clock::now();
    while (!drivers::stop_requested()) {
      apply_reports();
      const double due_sim = anchor_sim + std::chrono::duration<double>(Clock::now() - anchor_wall).count();
      int steps = 0;
      while (cell_.simulated_s() + dt / 2 < due_sim && steps < 24) {
        cell_.step();
        ++steps;
      }
      if (due_sim - cell_.simulated_s() > 0.25) {  // too far behind to catch up: let it go
        anchor_wall = Clock::now();
        anchor_sim = cell_.simulated_s();
      }
      if (serve_requests() || (!o_.stream.empty() && stream_due.due() && capture(o_.stream))) {
        anchor_wall = Clock::now();  // a settle ran ahead, a picture took time: go on from here
        anchor_sim = cell_.simulated_s();
      }
      if (truth_due.due()) publish_truth(0);
      if (status_due.due()) {
        const double wall = std::chrono::duration<double>(Clock::now() - last_status_wall).count();
        factor_ = wall > 0 ? (cell_.simulated_s() - last_status_sim) / wall : 0;
        last_status_wall = Clock::now();
        last_status_sim = cell_.simulated_s();
        publish_status(moved_ ? "running" : "started");
      }
      std::this_thread::sleep_until(anchor_wall + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(
                                                      cell_.simulated_s() + dt - anchor_sim)));
    }
    int64_t updates = 0, refused = 0, dropped = 0;
    {
      std::lock_guard lock(mutex_);  // the bus's thread still counts
      updates = tool_updates_, refused = refused_, dropped = requests_dropped_;
    }
    std::fprintf(stderr, "%s: stopped after %.1f simulated s (%lld steps); %lld tool updates, %lld statuses refused\n",
                 kSender, cell_.simulated_s(), static_cast<long long>(cell_.steps()), static_cast<long long>(updates),
                 static_cast<long long>(refused));
    if (dropped > 0)
      std::fprintf(stderr, "%s: %lld requests dropped (more than 64 waiting at once)\n", kSender,
                   static_cast<long long>(dropped));
    for (const auto& [channel, reasons] : bus_->malformed())
      for (const auto& [reason, count] : reasons)
        std::fprintf(stderr, "%s: %llu %s on %s, refused\n", kSender, static_cast<unsigned long long>(count),
                     reason.c_str(), channel.c_str());
  }

 private:
  // The signature screen (bus/signed_screen.h), one per channel: the two arms' drivers share a
  // sender name, and each numbers its own messages.
  template <class Msg>
  bool believe(bus::SignedScreen& screen, const Msg& m) {  // with mutex_ held
    if (Status s = screen.screen(m, m.header.seq); !s.is_ok()) {
      ++refused_;
      return false;
    }
    screen.accept(m.header, m.header.seq);
    ++tool_updates_;
    return true;
  }

  void apply_reports() {
    std::lock_guard lock(mutex_);
    for (int g = 0; g < 2; ++g) {
      const ToolReport& r = reports_[g];
      if (!r.pose && !r.opening) continue;
      const GripperTruth was = cell_.gripper(g);
      const ToolPose pose = r.pose.value_or(was.tool);
      const double opening = r.opening.value_or(was.opening_m);
      // "started" until a driver puts a tool somewhere else than the scene started it.
      if (cv::norm(pose.position - was.tool.position) > 1e-3 || std::abs(opening - was.opening_m) > 1e-3 ||
          cv::norm(pose.rotation() - was.tool.rotation(), cv::NORM_INF) > 1e-3)
        moved_ = true;
      cell_.set_tool(g, pose, opening);
    }
  }

  // The requests waiting, in order; whether any ran.
  bool serve_requests() {
    std::deque<graspflow_msgs::world_request_t> todo;
    {
      std::lock_guard lock(mutex_);
      todo.swap(requests_);
    }
    for (const auto& r : todo) {
      // Anyone may ask (requests move nothing), so a settle is bounded: 10 simulated s at most.
      if (std::isfinite(r.settle_mm) && std::isfinite(r.settle_max_s) && r.settle_mm > 0 && r.settle_max_s > 0) {
        publish_status("settling");
        cell_.settle(r.settle_mm, std::min(r.settle_max_s, 10.0));
      }
      if (!r.camera.empty() && !capture(r.camera))
        std::fprintf(stderr, "%s: request %lld: no camera '%s'\n", kSender, static_cast<long long>(r.request_id),
                     drivers::clipped(r.camera).c_str());
      last_request_id_ = r.request_id;
      publish_status(moved_ ? "running" : "started");
    }
    return !todo.empty();
  }

  // Renders a camera and publishes its images, then the truth of that frame.
  bool capture(const std::string& camera) {
    const int index = cell_.camera_index(camera);
    if (index < 0) return false;
    const int64_t frame = ++frame_;
    // The picture is where its frame begins: a graph that reads it continues this record.
    Provenance record;
    record.capture_utime = bus::now_utime();
    record.origin = kSender;
    CameraImages images = cell_.render(index, frame);
    const StageCall render{kSender, "render " + camera, record.capture_utime, bus::now_utime()};
    record.stages.push_back(render);
    const graspflow_msgs::provenance_t provenance = bus::to_message(record);
    trace_.slice(render.stage, render.start_utime, render.end_utime, frame);
    const bool stereo = !images.right.empty();
    for (auto [eye, image] : {std::pair{"LEFT", &images.left}, std::pair{"RIGHT", &images.right}}) {
      if (image->empty()) continue;
      bus_->publish(image_channel(o_.prefix, camera, stereo ? eye : images.depth.empty() ? "" : "COLOR"),
                    to_image_message(*image, frame, kSender, o_.encoding, provenance));
    }
    if (!images.depth.empty())
      bus_->publish(image_channel(o_.prefix, camera, "DEPTH"), to_image_message(images.depth, frame, kSender, "mono16", provenance));
    publish_truth(frame);
    return true;
  }

  void publish_truth(int64_t frame) {
    graspflow_msgs::world_truth_t m = to_message(cell_.truth(), o_.scene, boot_id_, frame);
    m.header.seq = ++truth_seq_;
    m.header.utime = bus::now_utime();
    m.header.sender = kSender;
    bus_->publish(o_.prefix + "_TRUTH", m);
  }

  void publish_status(const std::string& state) {
    graspflow_msgs::world_status_t m;
    m.header.seq = ++status_seq_;
    m.header.utime = bus::now_utime();
    m.header.sender = kSender;
    m.boot_id = boot_id_;
    m.state = state;
    m.scene = o_.scene;
    m.seed = static_cast<int64_t>(o_.seed);
    m.towels = static_cast<int32_t>(cell_.physics().cloths());
    m.simulated_s = cell_.simulated_s();
    m.real_time_factor = factor_;
    m.steps = cell_.steps();
    m.last_request_id = last_request_id_;
    m.last_frame = frame_;
    std::lock_guard lock(mutex_);
    m.tool_updates = tool_updates_;
    m.refused = refused_;
    m.malformed = static_cast<int64_t>(bus_->decode_failures());
    bus_->publish(o_.prefix + "_STATUS", m);
  }

  const Options& o_;
  Cell cell_;
  drivers::ActivityTrace trace_{kSender, "pictures"};
  std::shared_ptr<bus::LcmBus> bus_;
  int64_t boot_id_;
  std::mutex mutex_;  // what the subscriptions write: the reports, requests and counts
  std::array<std::optional<bus::SignedScreen>, 2> arm_screens_, gripper_screens_;
  std::array<ToolReport, 2> reports_;
  std::deque<graspflow_msgs::world_request_t> requests_;
  int64_t requests_dropped_ = 0, tool_updates_ = 0, refused_ = 0;
  std::vector<bus::LcmBus::Subscription> subs_;
  bool moved_ = false;
  int64_t frame_ = 0, truth_seq_ = 0, status_seq_ = 0, last_request_id_ = 0;
  double factor_ = 0;
};

// Every camera's first image to DIR/CAMERA[_left|_right].png, for a look at the scene.
int snapshot(const Options& o, const CellSpec& spec) {
  Cell cell(spec);
  std::error_code ec;
  std::filesystem::create_directories(o.snapshot, ec);
  for (size_t i = 0; i < spec.cameras.size(); ++i) {
    const CameraImages images = cell.render(static_cast<int>(i), 1);
    const std::string base = o.snapshot + "/" + spec.cameras[i].name;
    const bool stereo = !images.right.empty();
    for (auto [eye, image] : {std::pair{"_left", &images.left}, std::pair{"_right", &images.right},
                              std::pair{"_depth", &images.depth}}) {
      if (image->empty()) continue;
      const std::string path = base + (stereo || image == &images.depth ? eye : "") + ".png";
      if (!cv::imwrite(path, *image)) {
        std::fprintf(stderr, "%s: cannot write %s\n", kSender, path.c_str());
        return 1;
      }
      std::printf("%s\n", path.c_str());
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  keep_freed_memory();  // each picture allocates and frees buffers of megabytes (engine/allocator.h)
  Options o;
  CLI::App app{"graspflow-world: the simulated robot cell, moved by the arm and gripper drivers, seen by cameras over LCM"};
  app.add_option("--lcm-url", o.url, "LCM URL (ttl=0: this machine only)")->capture_default_str();
  app.add_option("--key-file", o.key_file, "The key the drivers sign their status with (graspflow keygen FILE)");
  app.add_option("--channel-prefix", o.prefix, "Channels PREFIX_STATUS, _TRUTH, _REQUEST and the cameras' PREFIX_CAMERA[_LEFT|_RIGHT]")
      ->capture_default_str();
  app.add_option("--scene", o.scene, "pile: towels tossed onto the pile table; hanging: one held by the right gripper; two_corners: one "
                 "held by two adjacent corners, a gripper each, at the hanging place (graspflow fold --from untwist)")
      ->capture_default_str()->check(CLI::IsMember({"pile", "hanging", "two_corners"}));
  app.add_option("--towels", o.towels, "Towels in the pile")->capture_default_str()->check(CLI::Range(1, 10));
  app.add_option("--seed", o.seed, "The scene's random draw: each seed gives the same world")->capture_default_str();
  app.add_option("--towel-seed", o.towel_seed,
                 "Draw the towel as source 000 section V does (32 to 48 by 32 to 78 cm, stiffness, plain, striped or "
                 "checked in two of ten colours, none green) from this seed; 0: the standard 40 x 60 cm towel")
      ->capture_default_str();
  app.add_option("--resolution", o.resolution, "Cloth nodes along a towel's longer side")->capture_default_str()
      ->check(CLI::Range(4, 80));
  app.add_option("--crumple", o.crumple, "pile: the toss's random push (m/s); 0 drops each towel flat")
      ->capture_default_str()->check(CLI::Range(0.0, 5.0));
  app.add_option("--left-arm", o.arm[0], "The left arm driver's channel prefix (its PREFIX_STATUS moves the left tool)")
      ->capture_default_str();
  app.add_option("--right-arm", o.arm[1], "The right arm driver's channel prefix")->capture_default_str();
  app.add_option("--left-gripper", o.gripper[0], "The left gripper driver's channel prefix")->capture_default_str();
  app.add_option("--right-gripper", o.gripper[1], "The right gripper driver's channel prefix")->capture_default_str();
  app.add_option("--status-hz", o.status_hz, "Status messages per second")->capture_default_str()
      ->check(CLI::Range(0.1, 100.0));
  app.add_option("--truth-hz", o.truth_hz, "Ground-truth messages per second (besides one with every frame)")
      ->capture_default_str()->check(CLI::Range(0.1, 100.0));
  app.add_option("--stream", o.stream, "A camera to publish at --stream-hz without being asked (stereo, top, rgbd)");
  app.add_option("--stream-hz", o.stream_hz, "Frames per second of --stream")->capture_default_str()
      ->check(CLI::Range(0.01, 30.0));
  app.add_option("--encoding", o.encoding, "Image encoding: bgr8, png or jpeg")->capture_default_str()
      ->check(CLI::IsMember({"bgr8", "png", "jpeg"}));
  app.add_option("--image-scale", o.image_scale, "Render every camera at this fraction of its size")
      ->capture_default_str()->check(CLI::Range(0.05, 1.0));
  app.add_option("--max-age-s", o.max_age_s, "Refuse drivers' statuses older than this")->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--trace", o.trace,
                 "Write a Chrome/Perfetto trace (a slice per picture rendered, numbered by its frame) to FILE at "
                 "exit; graspflow trace merges it with those of the graphs that read the pictures");
  app.add_option("--snapshot", o.snapshot, "Write each camera's view of the start state to DIR/CAMERA.png and exit");
  CLI11_PARSE(app, argc, argv);

  CellSpec spec = CellSpec::standard();
  parse_scene(o.scene, spec.scene);
  spec.towels = o.towels;
  spec.seed = o.seed;
  if (o.towel_seed > 0) spec.towel = sim::random_towel(o.towel_seed);
  spec.towel.resolution = o.resolution;
  spec.crumple = o.crumple;
  for (CameraSpec& c : spec.cameras) {
    c.size = cv::Size(std::max(8, static_cast<int>(c.size.width * o.image_scale)),
                      std::max(8, static_cast<int>(c.size.height * o.image_scale)));
    c.focal_px *= o.image_scale;
  }
  if (!o.stream.empty() && std::none_of(spec.cameras.begin(), spec.cameras.end(),
                                        [&](const CameraSpec& c) { return c.name == o.stream; })) {
    std::fprintf(stderr, "%s: --stream: no camera '%s'\n", kSender, o.stream.c_str());
    return 2;
  }
  if (!o.snapshot.empty()) return snapshot(o, spec);
  if (o.key_file.empty()) {
    std::fprintf(stderr, "%s: --key-file is required: the world believes only the drivers' signed status\n", kSender);
    return 2;
  }
  int exit_code = 0;
  auto connection = drivers::connect(kSender, o.key_file, o.url, exit_code);
  if (!connection) return exit_code;
  drivers::install_stop_signals();
  World world(o, spec, connection->bus, connection->key);
  world.run();
  if (!o.trace.empty() && !world.write_trace(o.trace)) {
    std::fprintf(stderr, "%s: cannot write %s\n", kSender, o.trace.c_str());
    return 1;
  }
  return 0;
}
