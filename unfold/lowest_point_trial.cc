#include "unfold/lowest_point_trial.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include "bus/bus.h"
#include "bus/lcm_section.h"
#include "drivers/client/robot_client.h"
#include "engine/log.h"
#include "engine/registry.h"
#include "graspflow_msgs/grasp_plan_t.hpp"
#include "stages/act/grasp.h"
#include "world/client.h"
#include "world/live_graph.h"

namespace graspflow::unfold {

namespace {

constexpr double kPi = 3.14159265358979323846;
const char* const kSender = "graspflow-hanging-trial";
using Clock = std::chrono::steady_clock;

drivers::Vec3d v3(const cv::Vec3d& v) { return {v[0], v[1], v[2]}; }
cv::Vec3d cv3(const double (&a)[3]) { return {a[0], a[1], a[2]}; }

std::string fmt(const char* format, auto... args) {
  char buf[240];
  std::snprintf(buf, sizeof buf, format, args...);
  return buf;
}

// The grasp the graph planned for one picture, in the arms' base frame.
struct Aim {
  cv::Vec3d position, approach, closing;
};

// The towel's lowest node in a truth (the hanging scene has one towel).
struct Lowest {
  int node = -1;
  cv::Vec3d at;
};

Lowest lowest_node(const graspflow_msgs::towel_truth_t& towel) {
  Lowest l;
  for (int i = 0; i < towel.num_nodes; ++i) {
    const cv::Vec3d p = world::node_position(towel, i);
    if (l.node < 0 || p[2] < l.at[2]) l = {i, p};
  }
  return l;
}

// The nodes of towel 0 the gripper named `name` holds, by the truth.
std::vector<int> held_nodes(const graspflow_msgs::world_truth_t& truth, const std::string& name) {
  std::vector<int> nodes;
  for (const auto& g : truth.grippers)
    if (g.name == name)
      for (int i = 0; i < g.num_held; ++i)
        if (g.held_towel[static_cast<size_t>(i)] == 0) nodes.push_back(g.held_node[static_cast<size_t>(i)]);
  return nodes;
}

class Trial {
 public:
  Trial(const LowestPointOptions& o, Graph graph, std::shared_ptr<bus::LcmBus> lcm, const bus::CommandKey& key,
        LowestPointResult& result)
      : o_(o),
        lcm_(std::move(lcm)),
        result_(result),
        planner_(lcm_, key, kSender),
        left_arm_(lcm_, o.left_arm, key, kSender),
        right_arm_(lcm_, o.right_arm, key, kSender),
        left_jaws_(lcm_, o.left_gripper, key, kSender),
        right_jaws_(lcm_, o.right_gripper, key, kSender),
        world_(lcm_, o.world),
        graph_(std::move(graph), lcm_, o.graph) {
    plan_sub_ = lcm_->subscribe<graspflow_msgs::grasp_plan_t>(
        o.plan_channel, [this](const graspflow_msgs::grasp_plan_t& m, const bus::LcmBus::Received&) {
          std::lock_guard lock(mutex_);
          plans_[m.header.seq] = m;
        });
  }
  ~Trial() { graph_.stop(); }

  Status connect() {
    if (Status s = world_.connect(30); !s.is_ok()) return s;
    const auto silent = [&] {
      return !left_arm_.status() || !right_arm_.status() || !left_jaws_.status() || !right_jaws_.status();
    };
    for (int i = 0; i < 300 && silent(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (silent()) return Status::error("an arm or gripper driver is silent (" + o_.left_arm + ", " + o_.right_arm + ", " +
                                       o_.left_gripper + ", " + o_.right_gripper + ")");
    return graph_.start();
  }

  int run() {
    const auto wall0 = Clock::now();
    const double sim0 = simulated_now();
    const int status = procedure();
    result_.wall_s = std::chrono::duration<double>(Clock::now() - wall0).count();
    result_.simulated_s = simulated_now() - sim0;
    return status;
  }

 private:
  int procedure() {
    const cv::Vec3d hanging(o_.hanging.at(0), o_.hanging.at(1), o_.hanging.at(2));
    if (Status s = drivers::in_order({[&] { return left_jaws_.open(0.085); },
                             [&] { return right_arm_.move(v3(hanging), {kPi, 0, 0}, o_.speed, "hold up"); }});
        !s.is_ok())
      return fault(s);
    note(fmt("held up at (%.2f, %.2f, %.2f)", hanging[0], hanging[1], hanging[2]));

    std::optional<Aim> aim;
    Lowest lowest;
    graspflow_msgs::world_truth_t seen;  // the truth of the picture the grasp was planned on
    for (int view = 0; view < o_.max_views && !aim; ++view) {
      if (interrupted()) return stop("interrupted before view " + std::to_string(view + 1));
      const double yaw = view * o_.turn_deg * kPi / 180;
      if (view > 0) {
        if (Status s = right_arm_.move(v3(hanging), {kPi, 0, yaw}, o_.speed, "turn"); !s.is_ok()) return fault(s);
      }
      auto truth = world_.request(0.1, 3, o_.camera);
      if (!truth) return fault(truth.status());
      ++result_.views;
      graph_.wait_for(truth->frame, Clock::now());
      seen = *truth;
      if (seen.num_towels < 1) return stop("the world has no towel");
      lowest = lowest_node(seen.towels[0]);
      std::lock_guard lock(mutex_);
      const auto it = plans_.find(truth->frame);
      std::string why = "no plan for its picture (nothing seen in the cone, or the frame lost)";
      if (it != plans_.end()) {
        why = it->second.num_candidates == 0 ? "no grasp planned" : "";
        for (const auto& c : it->second.candidates) {
          if (c.feasible) {
            aim = Aim{cv3(c.base_position), cv::normalize(cv3(c.base_approach)), cv::normalize(cv3(c.base_closing))};
            break;
          }
          if (why.empty()) why = c.rejected_because;
        }
      }
      note(fmt("view %d (frame %lld, turned %.0f deg): ", view + 1, static_cast<long long>(truth->frame), yaw * 180 / kPi) +
           (aim ? fmt("grasp at (%.3f, %.3f, %.3f)", aim->position[0], aim->position[1], aim->position[2]) : why));
      if (!aim) result_.plan = why;
    }
    if (!aim) return stop(std::to_string(result_.views) + " views without a grasp within reach (" + result_.plan + ")");
    result_.planned = true;
    result_.aim_error_m = cv::norm(aim->position - lowest.at);
    note(fmt("by the truth, the towel's lowest point was at (%.3f, %.3f, %.3f)", lowest.at[0], lowest.at[1], lowest.at[2]));
    result_.plan = fmt("at (%.3f, %.3f, %.3f), approaching along (%.2f, %.2f, %.2f), closing along (%.2f, %.2f, %.2f)",
                       aim->position[0], aim->position[1], aim->position[2], aim->approach[0], aim->approach[1],
                       aim->approach[2], aim->closing[0], aim->closing[1], aim->closing[2]);

    // The left gripper takes it: in along the approach from 10 cm back, and closes.
    const cv::Vec3d rpy = vision::GraspActor::tool_rpy(aim->approach, aim->closing);
    const drivers::Vec3d r{rpy[0], rpy[1], rpy[2]};
    if (Status s = drivers::in_order({[&] { return left_arm_.move(v3(aim->position - aim->approach * 0.1), r, o_.speed, "approach"); },
                             [&] { return left_arm_.move(v3(aim->position), r, 0.1, "grasp"); },
                             [&] { return left_jaws_.close(20); }});
        !s.is_ok()) {
      if (s.reason() != "workspace") return fault(s);
      return stop("the left arm refused the grasp: " + s.message());
    }
    auto closed = world_.request(0, 0);
    if (!closed) return fault(closed.status());
    const std::vector<int> held = held_nodes(*closed, "left");
    result_.closed_on_cloth = !held.empty();
    for (int n : held) {
      const cv::Vec3d p = world::node_position(seen.towels[0], n);
      const double above = p[2] - lowest.at[2], d = cv::norm(p - lowest.at);
      if (result_.lowest_gap_m < 0 || above < result_.lowest_gap_m) result_.lowest_gap_m = above;
      if (result_.lowest_distance_m < 0 || d < result_.lowest_distance_m) result_.lowest_distance_m = d;
    }
    note(fmt("the left gripper closed on %zu nodes", held.size()));

    // The right lets go: the towel hangs from what the left holds.
    if (Status s = right_jaws_.open(0.085); !s.is_ok()) return fault(s);
    auto after = world_.request(0.1, 3);
    if (!after) return fault(after.status());
    result_.held_after_release = !held_nodes(*after, "left").empty();
    note(std::string("the right gripper let go; the left ") + (result_.held_after_release ? "holds" : "lost") + " the towel");
    result_.by_lowest_point =
        result_.closed_on_cloth && result_.held_after_release && result_.lowest_gap_m <= o_.lowest_within_m;
    if (!result_.closed_on_cloth) result_.verdict = "the left gripper closed on nothing";
    else if (!result_.held_after_release) result_.verdict = "the towel fell when the right gripper let go";
    else
      result_.verdict = fmt("held %s its lowest point: the lowest held cloth %.1f cm above it (up to %.1f cm counts)",
                            result_.by_lowest_point ? "by" : "not by", result_.lowest_gap_m * 100,
                            o_.lowest_within_m * 100);
    return result_.by_lowest_point ? 0 : 1;
  }

  int fault(const Status& s) { return stop("the cell failed: " + s.message()); }
  int stop(const std::string& why) {
    result_.stopped = why;
    if (result_.verdict.empty()) result_.verdict = "no grasp taken: " + why;
    note(why);
    return 1;
  }
  void note(const std::string& step) {
    result_.log.push_back(step);
    log_note(std::string(kSender) + ": " + step);
  }
  bool interrupted() const { return o_.interrupted && o_.interrupted->load(); }
  double simulated_now() const {
    const auto s = world_.status();
    return s ? s->simulated_s : 0;
  }

  const LowestPointOptions& o_;
  std::shared_ptr<bus::LcmBus> lcm_;
  LowestPointResult& result_;
  drivers::PlannerPresence planner_;
  drivers::ArmClient left_arm_, right_arm_;
  drivers::GripperClient left_jaws_, right_jaws_;
  world::WorldClient world_;
  world::LiveGraph graph_;
  std::mutex mutex_;
  std::map<int64_t, graspflow_msgs::grasp_plan_t> plans_;  ///< by the world's frame number
  bus::LcmBus::Subscription plan_sub_;
};

}  // namespace

int run_lowest_point_trial(const LowestPointOptions& o, LowestPointResult& result) {
  if (o.hanging.size() != 3) {
    log_note("the hanging place is x,y,z");
    return 2;
  }
  auto start = world::start_procedure(o.key_file, o.graph, o.graph_overrides);
  if (!start) {
    log_note(start.message());
    return 2;
  }
  Trial trial(o, std::move(start->graph), start->lcm, start->key, result);
  if (Status s = trial.connect(); !s.is_ok()) {
    log_note(s.message());
    return 2;
  }
  return trial.run();
}

std::string to_text(const LowestPointResult& r) {
  std::ostringstream out;
  out << "trial: " << (r.by_lowest_point ? "held by its lowest point" : "not held by its lowest point") << "\n";
  out << "  by the world's truth: " << r.verdict << "\n";
  if (!r.stopped.empty()) out << "  stopped: " << r.stopped << "\n";
  out << "  views: " << r.views << "\n";
  out << "  grasp: " << (r.planned ? "planned " : "none: ") << r.plan << "\n";
  if (r.aim_error_m >= 0) out << fmt("  aim: %.1f cm from the true lowest point\n", r.aim_error_m * 100);
  if (r.lowest_gap_m >= 0)
    out << fmt("  held: lowest held node %.1f cm above the true lowest point, the nearest %.1f cm from it\n",
               r.lowest_gap_m * 100, r.lowest_distance_m * 100);
  out << fmt("  time: %.1f s wall, %.1f s simulated\n", r.wall_s, r.simulated_s);
  out << "steps:\n";
  for (const std::string& s : r.log) out << "  " << s << "\n";
  return out.str();
}

}  // namespace graspflow::unfold
