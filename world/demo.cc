// graspflow-world-demo: the loop closed, scripted on the world's ground truth (docs/world.md).
// Against graspflow-world and its four drivers, it picks the towel from the pile at its true
// middle with the right gripper, lifts it into the hanging area, turns it 16 times by 12
// degrees (letting it settle after each turn, as source 000 does before each view), grasps the
// true lowest corner with the left gripper from below, and pulls the two grips apart until the
// world says the cloth slides in them (taut). The world's truth then says which corners are
// held. It exits 0 when the left gripper holds the corner it went for, 1 when not (and why).
//
// Every motion goes through the real drivers as signed commands (drivers/client); the script
// reads where the cloth is from the truth, which only a simulation has: perception replaces it
// in the folding procedure (issue 17).
#include <algorithm>
#include <cmath>
#include <cstdio>

#include <CLI/CLI.hpp>

#include "bus/bus.h"
#include "drivers/client/robot_client.h"
#include "drivers/common/runtime.h"
#include "world/client.h"

using namespace graspflow;
using namespace graspflow::world;

namespace {

constexpr double kPi = 3.14159265358979323846;
const char* const kSender = "graspflow-world-demo";

struct Options {
  std::string url = bus::kDefaultUrl;
  std::string key_file;
  std::string world = "WORLD";
  std::string left_arm = "GRASPFLOW_LEFT_ARM", right_arm = "GRASPFLOW_RIGHT_ARM";
  std::string left_gripper = "GRASPFLOW_LEFT_GRIPPER", right_gripper = "GRASPFLOW_RIGHT_GRIPPER";
  int turns = 16;
  double turn_deg = 12;
  double speed = 0.3;
  std::string camera = "stereo";  // a picture after each turn ("" for none)
  std::vector<double> hanging{0.7, 0.0, 1.45};
};

void say(const char* format, auto... args) {
  std::printf(format, args...);
  std::printf("\n");
  std::fflush(stdout);
}

// Carries on while each step succeeds; the first failure ends the demo with its reason.
#define STEP(expr)                                                          \
  do {                                                                      \
    if (Status step_status = (expr); !step_status.is_ok()) {                \
      std::fprintf(stderr, "%s: %s\n", kSender, step_status.message().c_str()); \
      return 1;                                                             \
    }                                                                       \
  } while (0)

drivers::Vec3d v3(const cv::Vec3d& v) { return {v[0], v[1], v[2]}; }

// The fingers pointing down, turned `yaw` about the vertical.
drivers::Vec3d down(double yaw) { return {kPi, 0, yaw}; }

// The towel's true middle: the node nearest the nodes' mean, across the table (a crumpled
// towel may have no cloth at the mean itself); the top layer there (the highest node within
// 2 cm of it).
cv::Vec3d true_middle(const graspflow_msgs::towel_truth_t& t) {
  cv::Vec3d mean(0, 0, 0);
  for (int i = 0; i < t.num_nodes; ++i) mean += node_position(t, i);
  mean /= static_cast<double>(std::max(1, t.num_nodes));
  cv::Vec3d nearest = mean;
  double best = 1e9;
  for (int i = 0; i < t.num_nodes; ++i) {
    const cv::Vec3d p = node_position(t, i);
    if (const double d = std::hypot(p[0] - mean[0], p[1] - mean[1]); d < best) best = d, nearest = p;
  }
  double top = nearest[2];
  for (int i = 0; i < t.num_nodes; ++i) {
    const cv::Vec3d p = node_position(t, i);
    if (std::hypot(p[0] - nearest[0], p[1] - nearest[1]) < 0.02) top = std::max(top, p[2]);
  }
  return {nearest[0], nearest[1], top};
}

// The horizontal direction the cloth runs in near corner k (its nodes within 6 cm): the jaws
// close across it, so the corner's cloth lies between them.
double corner_yaw(const graspflow_msgs::towel_truth_t& t, int k) {
  const cv::Vec3d c = corner_position(t, k);
  double sxx = 0, sxy = 0, syy = 0, mx = 0, my = 0;
  int n = 0;
  for (int i = 0; i < t.num_nodes; ++i) {
    const cv::Vec3d p = node_position(t, i);
    if (cv::norm(p - c) > 0.06) continue;
    mx += p[0], my += p[1], ++n;
  }
  if (n < 2) return 0;
  mx /= n, my /= n;
  for (int i = 0; i < t.num_nodes; ++i) {
    const cv::Vec3d p = node_position(t, i);
    if (cv::norm(p - c) > 0.06) continue;
    sxx += (p[0] - mx) * (p[0] - mx), sxy += (p[0] - mx) * (p[1] - my), syy += (p[1] - my) * (p[1] - my);
  }
  const double angle = 0.5 * std::atan2(2 * sxy, sxx - syy);  // the principal direction's heading
  // The tool's y (the closing direction) is (-sin yaw, cos yaw, 0): along the principal direction.
  return std::atan2(-std::cos(angle), std::sin(angle));
}

int lowest_free_corner(const graspflow_msgs::towel_truth_t& t) {
  int best = -1;
  for (int k = 0; k < 4; ++k)
    if (t.held_by[k] < 0 && (best < 0 || t.corners[k][2] < t.corners[best][2])) best = k;
  return best;
}

int run(const Options& o) {
  auto key = bus::CommandKey::load(o.key_file);
  if (!key) {
    std::fprintf(stderr, "%s: %s\n", kSender, key.message().c_str());
    return 2;
  }
  auto lcm = bus::LcmBus::open(o.url);
  if (!lcm) {
    std::fprintf(stderr, "%s: %s\n", kSender, lcm.message().c_str());
    return 1;
  }
  drivers::PlannerPresence planner(*lcm, *key, kSender);
  drivers::ArmClient left(*lcm, o.left_arm, *key, kSender), right(*lcm, o.right_arm, *key, kSender);
  drivers::GripperClient left_jaws(*lcm, o.left_gripper, *key, kSender), right_jaws(*lcm, o.right_gripper, *key, kSender);
  WorldClient world(*lcm, o.world);
  STEP(world.connect());

  // 1. The towel from the pile, by its true middle.
  auto truth = world.request(0.1, 5);
  if (!truth) STEP(truth.status());
  if (truth->num_towels < 1) STEP(Status::error("the world has no towel"));
  const cv::Vec3d middle = true_middle(truth->towels[0]);
  say("pick: the towel's middle at %.3f, %.3f, %.3f", middle[0], middle[1], middle[2]);
  STEP(right_jaws.open(0.085));
  STEP(right.move(v3(middle + cv::Vec3d(0, 0, 0.15)), down(0), o.speed, "approach"));
  STEP(right.move(v3(middle - cv::Vec3d(0, 0, 0.01)), down(0), 0.1, "grasp"));
  STEP(right_jaws.close(20));
  STEP(right.move(v3(middle + cv::Vec3d(0, 0, 0.45)), down(0), o.speed, "lift"));
  const cv::Vec3d hang(o.hanging[0], o.hanging[1], o.hanging[2]);
  double yaw = -o.turns * o.turn_deg / 2 * kPi / 180;  // the turns end as far one way as they began the other
  STEP(right.move(v3(hang), down(yaw), o.speed, "hang"));
  truth = world.request(0.1, 5, o.camera);
  if (!truth) STEP(truth.status());
  const auto& held = truth->grippers[1];
  say("lifted: the right gripper holds %d nodes; lowest node %.3f m up", held.num_held,
      [&] {
        double z = 1e9;
        for (const auto& p : truth->towels[0].nodes) z = std::min(z, static_cast<double>(p[2]));
        return z;
      }());
  if (held.num_held == 0) STEP(Status::error("the pick missed: the right gripper holds nothing"));

  // 2. Turned in the hanging area, settled before each view.
  for (int i = 1; i <= o.turns; ++i) {
    yaw += o.turn_deg * kPi / 180;
    STEP(right.move(v3(hang), down(yaw), o.speed, "turn"));
    truth = world.request(0.1, 3, o.camera);
    if (!truth) STEP(truth.status());
  }
  say("turned %d times by %.0f degrees", o.turns, o.turn_deg);

  // 3. The lowest corner, from below with the left gripper, 4 cm in from its tip.
  const auto& towel = truth->towels[0];
  const int corner = lowest_free_corner(towel);
  if (corner < 0) STEP(Status::error("every corner is held"));
  const cv::Vec3d tip = corner_position(towel, corner);
  const double corner_turn = corner_yaw(towel, corner);
  say("lowest corner: %d at %.3f, %.3f, %.3f", corner, tip[0], tip[1], tip[2]);
  const drivers::Vec3d up{0, 0, corner_turn};
  STEP(left_jaws.open(0.085));
  STEP(left.move(v3(tip + cv::Vec3d(0, 0, -0.15)), up, o.speed, "approach"));
  STEP(left.move(v3(tip + cv::Vec3d(0, 0, 0.04)), up, 0.1, "grasp"));
  STEP(left_jaws.close(20));
  truth = world.request(0, 0);
  if (!truth) STEP(truth.status());
  {
    const auto& g = truth->grippers[0];
    const cv::Vec3d now = corner_position(truth->towels[0], corner);
    say("grasped: the left gripper holds %d nodes; its tool %.3f m from the corner's tip (which moved %.3f m)",
        g.num_held, cv::norm(cv::Vec3d(g.position[0], g.position[1], g.position[2]) - now), cv::norm(now - tip));
  }

  // 4. Pulled taut: the left grip away from the right, 1 cm at a time, until the world says
  // the cloth has slid in a grip (a real arm would feel the pull rise; or 60 cm).
  const cv::Vec3d right_at(truth->grippers[1].position[0], truth->grippers[1].position[1], truth->grippers[1].position[2]);
  cv::Vec3d left_at = tip + cv::Vec3d(0, 0, 0.04);
  const cv::Vec3d away = cv::normalize(left_at - right_at);
  bool taut = false;
  for (int i = 0; i < 60 && !taut; ++i) {
    left_at += away * 0.01;
    if (Status s = left.move(v3(left_at), up, 0.05, "pull"); !s.is_ok()) {
      say("pull stopped: %s", s.message().c_str());
      break;
    }
    truth = world.request(0, 0);
    if (!truth) STEP(truth.status());
    taut = truth->grippers[0].slid_m > 0.003 || truth->grippers[1].slid_m > 0.003;
    if (truth->grippers[0].num_held == 0) break;
  }
  truth = world.request(0.1, 2, o.camera);
  if (!truth) STEP(truth.status());

  // 5. What the world says is held.
  const auto& after = truth->towels[0];
  for (int k = 0; k < 4; ++k)
    say("corner %d: %s", k, after.held_by[k] < 0 ? "free" : truth->grippers[static_cast<size_t>(after.held_by[k])].name.c_str());
  const double apart = cv::norm(corner_position(after, corner) - right_at);
  say("%s; the left gripper holds %d nodes; its corner is %.3f m from the right grip", taut ? "taut" : "not taut",
      truth->grippers[0].num_held, apart);
  if (after.held_by[corner] != 0) {
    std::fprintf(stderr, "%s: the left gripper does not hold corner %d\n", kSender, corner);
    return 1;
  }
  say("the left gripper holds corner %d: the loop is closed", corner);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"graspflow-world-demo: pick, turn, grasp the lowest corner and pull taut, in graspflow-world"};
  app.add_option("--lcm-url", o.url, "LCM URL")->capture_default_str();
  app.add_option("--key-file", o.key_file, "The key the drivers check commands with")->required();
  app.add_option("--world", o.world, "The world's channel prefix")->capture_default_str();
  app.add_option("--left-arm", o.left_arm, "The left arm driver's channel prefix")->capture_default_str();
  app.add_option("--right-arm", o.right_arm, "The right arm driver's channel prefix")->capture_default_str();
  app.add_option("--left-gripper", o.left_gripper, "The left gripper driver's channel prefix")->capture_default_str();
  app.add_option("--right-gripper", o.right_gripper, "The right gripper driver's channel prefix")->capture_default_str();
  app.add_option("--turns", o.turns, "Turns in the hanging area")->capture_default_str()->check(CLI::Range(0, 30));
  app.add_option("--turn-deg", o.turn_deg, "Degrees a turn")->capture_default_str()->check(CLI::Range(0.0, 30.0));
  app.add_option("--speed", o.speed, "Tool speed between places (m/s)")->capture_default_str()
      ->check(CLI::Range(0.01, 0.5));
  app.add_option("--camera", o.camera, "The camera to take a picture with after each turn (\"\" for none)")
      ->capture_default_str();
  app.add_option("--hanging", o.hanging, "Where the towel is turned: x y z (m)")->expected(3)->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  return run(o);
}
