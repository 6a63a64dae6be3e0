#include "fold/cell_trial.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <functional>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "bus/bus.h"
#include "bus/lcm_section.h"
#include "drivers/client/robot_client.h"
#include "engine/log.h"
#include "engine/registry.h"
#include "engine/scheduler.h"
#include "fold/hanging_fit.h"
#include "fold/judge.h"
#include "fold/messages.h"
#include "fold/truth_picture.h"
#include "graspflow_msgs/corners3d_t.hpp"
#include "graspflow_msgs/grasp_plan_t.hpp"
#include "graspflow_msgs/image_t.hpp"
#include "sim/frames.h"
#include "stages/act/grasp.h"
#include "stages/lcm_codec.h"
#include "stages/segment/chroma_key.h"
#include "world/cell.h"
#include "world/client.h"
#include "world/live_graph.h"
#include "world/messages.h"

namespace graspflow::fold {

namespace {

constexpr double kPi = 3.14159265358979323846;
const char* const kSender = "graspflow-fold";
using Clock = std::chrono::steady_clock;

drivers::Vec3d v3(const cv::Vec3d& v) { return {v[0], v[1], v[2]}; }
cv::Vec3d cv3(const double (&a)[3]) { return {a[0], a[1], a[2]}; }
cv::Matx33d yaw_matrix(double yaw) { return sim::rpy_matrix(0, 0, yaw); }

// The cell's fixed geometry, as a real robot knows its own from its calibration.
struct Layout {
  world::CellSpec cell = world::CellSpec::standard();
  cv::Vec3d hanging{0.7, 0.0, 1.65};  ///< where a towel is turned in view of the stereo pair
  /// A grasp this close to the holding tool is at the held corner, not a free one.
  double held_radius_m = 0.12;
  double lift_m = 0.45;
};

// One arm and its gripper, with the world's index of the tool.
struct Hand {
  std::string name;
  int index;  ///< in world_truth_t.grippers
  drivers::ArmClient arm;
  drivers::GripperClient jaws;
  cv::Vec3d start;

  cv::Vec3d at() const {
    const auto s = arm.status();
    return s ? cv3(s->position) : start;
  }
  cv::Matx33d rotation() const {
    const auto s = arm.status();
    return s ? sim::rpy_matrix(s->rpy[0], s->rpy[1], s->rpy[2]) : sim::rpy_matrix(kPi, 0, 0);
  }
  bool holding() const { return jaws.status() && jaws.status()->holding; }
};

// A view the procedure took. The graph's plans carry the world's frame number for the stereo
// pair they came from (publish.lcm stamps the source's number), so a view finds its plan by
// `frame`, and a pair lost on the way (an image too big for a socket's buffer under load)
// leaves that one view without a plan instead of shifting every later plan onto the wrong view.
struct View {
  State corner;
  int attempt;
  double turned;       ///< radians about the vertical since the attempt began
  int64_t frame = -1;  ///< the world's frame number of its stereo pair
};

// What one corner attempt aims at: a feasible grasp of one view, in the arms' base frame.
struct Aim {
  int64_t view = -1;
  cv::Vec3d position, approach, closing;
  double score = 0;
};

class Trial {
 public:
  Trial(const TrialOptions& o, Graph graph, std::shared_ptr<bus::LcmBus> lcm, const bus::CommandKey& key,
        TrialResult& result)
      : o_(o),
        lcm_(std::move(lcm)),
        graph_(std::move(graph), lcm_, o.graph),
        result_(result),
        planner_(lcm_, key, kSender),
        hands_{Hand{"left", 0, {lcm_, o.left_arm, key, kSender}, {lcm_, o.left_gripper, key, kSender},
                    world::CellSpec::standard().grippers[0].start.position},
               Hand{"right", 1, {lcm_, o.right_arm, key, kSender}, {lcm_, o.right_gripper, key, kSender},
                    world::CellSpec::standard().grippers[1].start.position}},
        world_(lcm_, o.world),
        procedure_(o.from),
        holder_(o.from == State::Pickup ? 1 : 0) {
    plan_sub_ = lcm_->subscribe<graspflow_msgs::grasp_plan_t>(
        o.plan_channel, [this](const graspflow_msgs::grasp_plan_t& m, const bus::LcmBus::Received&) {
          std::lock_guard lock(mutex_);
          plans_[m.header.seq] = m;
        });
    corners_sub_ = lcm_->subscribe<graspflow_msgs::corners3d_t>(
        o.corners_channel, [this](const graspflow_msgs::corners3d_t& m, const bus::LcmBus::Received&) {
          std::lock_guard lock(mutex_);
          corners_[m.header.seq] = m;
        });
    for (const char* eye : {"COLOR", "DEPTH"})
      rgbd_subs_.push_back(lcm_->subscribe<graspflow_msgs::image_t>(
          world::image_channel(o.world, "rgbd", eye),
          [this, depth = std::string(eye) == "DEPTH"](const graspflow_msgs::image_t& m, const bus::LcmBus::Received&) {
            std::lock_guard lock(mutex_);
            (depth ? depth_ : colour_) = m;
          }));
  }

  Status connect() {
    if (Status s = world_.connect(30); !s.is_ok()) return s;
    for (Hand& h : hands_)
      for (int i = 0; i < 300 && !(h.arm.status() && h.jaws.status()); ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    for (Hand& h : hands_)
      if (!h.arm.status() || !h.jaws.status())
        return Status::error("the " + h.name + " arm or gripper driver is silent (" + h.arm.prefix() + ")");
    return Status::ok();
  }

  Status start_graph() { return graph_.start(); }
  ~Trial() { graph_.stop(); }

  int run() {
    const auto wall0 = Clock::now();
    const double sim0 = simulated_now();
    while (static_cast<int>(procedure_.log().size()) < o_.max_transitions) {
      const State s = procedure_.state();
      if (interrupted()) {
        result_.stopped = "interrupted in " + std::string(name(s));
        break;
      }
      if (at_goal(s)) {
        result_.stopped = "reached " + std::string(name(s));
        break;
      }
      if (s == State::Done) {
        result_.stopped = "the procedure is done";
        break;
      }
      const auto wall_before = Clock::now();
      const double sim_before = simulated_now();
      auto [event, reason] = step(s);
      Durations& d = result_.steps[std::string(name(s))];
      ++d.occurrences;
      d.wall_s += std::chrono::duration<double>(Clock::now() - wall_before).count();
      d.simulated_s += simulated_now() - sim_before;
      if (faulted_) break;  // the cell failed: no outcome to feed the machine
      if (event == Event::Folded) score_fold(s);
      if (!take(event, reason)) break;
      if (give_up_) {
        result_.stopped = reason;
        break;
      }
    }
    if (result_.stopped.empty()) result_.stopped = "stopped after " + std::to_string(procedure_.log().size()) + " transitions";
    result_.wall_s = std::chrono::duration<double>(Clock::now() - wall0).count();
    result_.simulated_s = simulated_now() - sim0;
    result_.log = procedure_.log();
    judge();
    // The truth agrees: for the second corner, one corner is held; for the untwist, two adjacent
    // ones; for the spread, two adjacent ones and the check told the side held right.
    bool truth_agrees = o_.until == State::SecondCorner ? result_.corners_held >= 1 : result_.two_corners;
    if (o_.until == State::Spread) truth_agrees = truth_agrees && !result_.untwists.empty() && result_.untwists.back().right();
    if (o_.until == State::Done) truth_agrees = result_.fold.folded;
    result_.reached = at_goal(procedure_.state()) && truth_agrees;
    return result_.reached ? 0 : 1;
  }

 private:
  bool interrupted() const { return o_.interrupted && o_.interrupted->load(); }

  // The untwist's check ends in spread or spread_long, by the side it found held: either is its end.
  bool at_goal(State s) const { return s == o_.until || (o_.until == State::Spread && s == State::SpreadLong); }

  double simulated_now() const {
    const auto s = world_.status();
    return s ? s->simulated_s : 0;
  }

  // Feeds the machine and says so on the bus and on stderr.
  bool take(Event e, const std::string& reason) {
    const auto step = procedure_.on(e, reason);
    if (!step) {
      result_.stopped = "the procedure has no transition for " + std::string(name(e)) + " in " +
                        std::string(name(procedure_.state())) + " (" + reason + ")";
      return false;
    }
    std::fprintf(stderr, "%s: %s -> %s on %s%s: %s\n", kSender, std::string(name(step->from)).c_str(),
                 std::string(name(step->to)).c_str(), std::string(name(step->event)).c_str(),
                 step->recovery ? " (recovery)" : "", reason.c_str());
    graspflow_msgs::header_t h;
    h.seq = step->index;
    h.utime = bus::now_utime();
    h.sender = kSender;
    lcm_->publish(o_.procedure_channel, to_message(procedure_, o_.trial, h));
    return true;
  }

  std::pair<Event, std::string> step(State s) {
    switch (s) {
      case State::Pickup: return pickup();
      case State::FirstCorner: return corner(false);
      case State::SecondCorner: return corner(true);
      case State::DropToPile: return drop_to_pile();
      case State::Untwist: return untwist();
      case State::Spread: return spread();
      case State::SpreadLong: return spread_long();
      case State::FirstFold: return first_fold();
      case State::Regrasp: return regrasp();
      case State::SecondFold: return second_fold();
      case State::Stack: return stack();
      // Not reached yet: a pickup that lifts several towels is not told apart from one
      // (source 000 drops the extras after the first corner grasp).
      default:
        return fault(Status::error("no step for state " + std::string(name(s))));
    }
  }

  // ---- a: the pickup -------------------------------------------------------------------

  // The pile table's towel, from the RGB-D camera over it: pixels whose colour is not the
  // table's or which lie above its plane, inside its top; their middle, then the top of the
  // cloth there. Source 000 uses segmentation and stereo; the cell's RGB-D camera gives both.
  Result<cv::Vec3d> pile_centre() {
    int64_t before = 0;
    {
      std::lock_guard lock(mutex_);
      if (colour_) before = colour_->header.seq;
    }
    auto truth = world_.request(0.1, 3, "rgbd");
    if (!truth) return truth.status();
    // The colour and depth images of the picture just taken: one frame number, newer than before.
    graspflow_msgs::image_t colour_msg, depth_msg;
    bool pair = false;
    for (int i = 0; i < 250 && !pair; ++i) {
      {
        std::lock_guard lock(mutex_);
        pair = colour_ && depth_ && colour_->header.seq > before && colour_->header.seq == depth_->header.seq;
        if (pair) colour_msg = *colour_, depth_msg = *depth_;
      }
      if (!pair) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (!pair) return Status::error("no RGB-D colour and depth images of one frame came within 5 s of the picture");
    auto colour = vision::from_message(colour_msg);
    if (!colour) return Status::error("the RGB-D colour image: " + colour.message());
    auto millimetres = vision::millimetres_from_message(depth_msg);
    if (!millimetres) return Status::error("the RGB-D depth image of frame " + std::to_string(truth->frame) + ": " + millimetres.message());
    const cv::Mat& depth = *millimetres;
    if (depth.size() != colour->bgr.size())
      return Status::error("the RGB-D depth image of frame " + std::to_string(truth->frame) + " is not of the colour's size");

    const world::CameraSpec* rgbd = layout_.cell.camera("rgbd");
    if (!rgbd) return Status::error("the cell has no rgbd camera");
    const world::CameraSpec& cam = *rgbd;
    const double f = cam.focal_px * depth.cols / cam.size.width, cx = depth.cols / 2.0, cy = depth.rows / 2.0;
    const world::TableSpec& table = layout_.cell.pile;
    const cv::Vec3d table_colour(table.colour[0], table.colour[1], table.colour[2]);
    std::vector<cv::Vec3d> cloth;
    for (int y = 0; y < depth.rows; ++y)
      for (int x = 0; x < depth.cols; ++x) {
        const uint16_t mm = depth.at<uint16_t>(y, x);
        if (mm == 0) continue;
        const double z = mm / 1000.0;
        const cv::Vec3d p = world::optical_to_cell(cam, {(x - cx) * z / f, (y - cy) * z / f, z});
        if (std::abs(p[0] - table.centre[0]) > table.size[0] / 2 - 0.02 ||
            std::abs(p[1] - table.centre[1]) > table.size[1] / 2 - 0.02 || p[2] < table.centre[2] - 0.01)
          continue;
        if (by_a_hand(p)) continue;  // the robot's own fingers and wrists, where its kinematics put them
        const cv::Vec3b c = colour->bgr.at<cv::Vec3b>(y, x);
        const bool not_table = cv::norm(cv::Vec3d(c[0], c[1], c[2]) - table_colour) > 40;
        if (not_table || p[2] > table.centre[2] + 0.015) cloth.push_back(p);
      }
    if (cloth.size() < 50) return Status::refused("pile_empty", std::to_string(cloth.size()) + " cloth points on the pile table");
    std::vector<double> xs, ys;
    for (const cv::Vec3d& p : cloth) xs.push_back(p[0]), ys.push_back(p[1]);
    std::nth_element(xs.begin(), xs.begin() + static_cast<long>(xs.size() / 2), xs.end());
    std::nth_element(ys.begin(), ys.begin() + static_cast<long>(ys.size() / 2), ys.end());
    const cv::Vec2d middle(xs[xs.size() / 2], ys[ys.size() / 2]);
    // The cloth point nearest the middle (a crumpled towel may have none at the middle itself),
    // then the top of the cloth within 2 cm of it.
    const cv::Vec3d* nearest = &cloth.front();
    for (const cv::Vec3d& p : cloth)
      if (std::hypot(p[0] - middle[0], p[1] - middle[1]) < std::hypot((*nearest)[0] - middle[0], (*nearest)[1] - middle[1]))
        nearest = &p;
    double top = (*nearest)[2];
    for (const cv::Vec3d& p : cloth)
      if (std::hypot(p[0] - (*nearest)[0], p[1] - (*nearest)[1]) < 0.02) top = std::max(top, p[2]);
    return cv::Vec3d((*nearest)[0], (*nearest)[1], top);
  }

  // Within 7 cm, across, of a tool's fingers or wrist (from 7 cm below its tool point up).
  bool by_a_hand(const cv::Vec3d& p) const {
    for (const Hand& h : hands_) {
      const cv::Vec3d at = h.at();
      if (std::hypot(p[0] - at[0], p[1] - at[1]) < 0.07 && p[2] > at[2] - 0.07) return true;
    }
    return false;
  }

  std::pair<Event, std::string> pickup() {
    if (++pickups_ > o_.max_pickups) {
      give_up_ = true;
      return {Event::NothingLifted, "giving up: " + std::to_string(o_.max_pickups) + " pickups did not get to " +
                                        std::string(name(o_.until))};
    }
    Hand& hand = hands_[1];  // the right arm reaches the pile table (y < 0)
    if (Status s = drivers::in_order({[&] { return hands_[0].jaws.open(0.085); }, [&] { return hand.jaws.open(0.085); },
                             [&] { return park(hands_[0]); }});
        !s.is_ok())
      return fault(s);
    auto centre = pile_centre();
    if (!centre) {
      if (centre.status().reason() == "pile_empty") return {Event::PileEmpty, centre.message()};
      return fault(centre.status());
    }
    const cv::Vec3d c = *centre;
    char where[96];
    std::snprintf(where, sizeof where, "the pile's middle at (%.3f, %.3f, %.3f)", c[0], c[1], c[2]);
    const drivers::Vec3d down{kPi, 0, 0};  // perpendicular to the table
    if (Status s = drivers::in_order({[&] { return hand.arm.move(v3(c + cv::Vec3d(0, 0, 0.15)), down, o_.speed, "approach"); },
                             [&] { return hand.arm.move(v3(c - cv::Vec3d(0, 0, 0.015)), down, 0.1, "grasp"); },
                             [&] { return hand.jaws.close(20); },
                             [&] { return hand.arm.move(v3(c + cv::Vec3d(0, 0, layout_.lift_m)), down, o_.speed, "lift"); },
                             [&] { return hand.arm.move(v3(layout_.hanging), down, o_.speed, "hang"); }});
        !s.is_ok())
      return fault(Status::error(std::string(where) + ": " + s.message()));
    if (!felt_holding(hand)) return {Event::NothingLifted, std::string(where) + ": the gripper came up empty"};
    holder_ = 1;
    return {Event::Lifted, std::string(where) + ", lifted by the " + hand.name + " gripper"};
  }

  // ---- c-f: a corner ---------------------------------------------------------------------

  std::pair<Event, std::string> corner(bool second) {
    Hand& holder = hands_[static_cast<size_t>(holder_)];
    Hand& grasper = hands_[static_cast<size_t>(1 - holder_)];
    const State state = second ? State::SecondCorner : State::FirstCorner;
    const std::string key(name(state));
    if (!holder.holding()) return {Event::TowelDropped, "the " + holder.name + " gripper no longer holds the towel"};
    if (Status s = drivers::in_order({[&] { return grasper.jaws.open(0.085); }, [&] { return park(grasper); },
                             [&] { return shake(holder); }});
        !s.is_ok())
      return fault(s);
    const cv::Vec3d hold_at = holder.at();
    const cv::Matx33d start = holder.rotation();
    lowest_corner_z_ = 1e9;
    std::optional<Aim> aim;
    const int64_t first_view = static_cast<int64_t>(views_.size());
    for (int i = 0; i < o_.views && !aim && !interrupted(); ++i) {
      // Pipelined, but never more than the graph's depth ahead of it: a loaded machine slows the
      // graph, and views it has not seen yet find no corner (nor should they pile up in its queue).
      wait_for_view(static_cast<int64_t>(views_.size()) - graph_.graph().pipeline.depth);
      const double turned = i * o_.turn_deg * kPi / 180;
      if (Status s = turn_to(holder, hold_at, start, turned); !s.is_ok()) return fault(s);
      if (Status s = look(View{state, procedure_.attempt(), turned}); !s.is_ok()) return fault(s);
      aim = best_aim(first_view, holder, second, false);
    }
    if (!aim) aim = best_aim(first_view, holder, second, true);  // the views still in the pipeline
    result_.frames_per_corner[key] += views_processed(first_view);
    if (!aim) return {Event::NotDetected, std::to_string(o_.views) + " views without a reachable corner (" + seen_since(first_view) + ")"};

    // Back to the view the corner was seen in, and one more look from there: cloth turned away
    // and back does not hang quite as it did, so the corner is taken from the new view where
    // the graph finds it again (within 10 cm), else from the old one.
    const View seen = views_.at(static_cast<size_t>(aim->view));
    if (Status s = turn_to(holder, hold_at, start, seen.turned); !s.is_ok()) return fault(s);
    if (Status s = look(seen); !s.is_ok()) return fault(s);
    const int64_t found_in = aim->view - first_view + 1;
    const std::optional<Aim> again = look_again(*aim, holder, second);
    if (again) aim = again;
    const bool seen_again = again.has_value();
    ++result_.attempts;
    score_detection(*aim);
    char what[160];
    std::snprintf(what, sizeof what, "view %lld's corner%s at (%.3f, %.3f, %.3f) by the %s gripper",
                  static_cast<long long>(found_in), seen_again ? " (seen again)" : "", aim->position[0], aim->position[1],
                  aim->position[2], grasper.name.c_str());
    const cv::Vec3d rpy = vision::GraspActor::tool_rpy(aim->approach, aim->closing);
    const drivers::Vec3d r{rpy[0], rpy[1], rpy[2]};
    // A motion the arm driver refuses (out of its workspace) fails the attempt, as a grasp that
    // cannot be carried out.
    if (Status s = drivers::in_order({[&] { return grasper.jaws.open(0.085); },
                             [&] { return grasper.arm.move(v3(aim->position - aim->approach * 0.1), r, o_.speed, "approach"); },
                             [&] { return grasper.arm.move(v3(aim->position), r, 0.1, "grasp"); },
                             [&] { return grasper.jaws.close(20); }});
        !s.is_ok()) {
      if (s.reason() != "workspace") return fault(s);
      return retreat(grasper, {Event::Missed, std::string(what) + ": " + s.message()});
    }
    score_grasp(grasper);
    if (!felt_holding(grasper)) {
      ++result_.misses;
      return retreat(grasper, {Event::Missed, std::string(what) + ": closed on nothing"});
    }
    // Pulled taut: the new grip 3 cm away from the holding one, level; a grasp of a mere edge
    // slides out.
    cv::Vec3d away = aim->position - holder.at();
    away[2] = 0;
    const cv::Vec3d pulled = aim->position + (cv::norm(away) > 1e-6 ? cv::normalize(away) : cv::Vec3d(0, 1, 0)) * 0.03;
    if (Status s = grasper.arm.move(v3(pulled), r, 0.05, "pull"); !s.is_ok()) return fault(s);
    if (auto settled = world_.request(0.1, 2); !settled) return fault(settled.status());
    if (!felt_holding(grasper)) {
      ++result_.misses;
      return retreat(grasper, {Event::Missed, std::string(what) + ": it slid out when pulled taut"});
    }
    if (!second) {
      // The towel now hangs from the corner: the pickup grip lets go, and the corner is
      // brought to the hanging place for the second corner, the fingers turned to point down
      // (closing along the same level direction), so that the wrist is above the towel, not
      // beside it in the camera's view.
      cv::Vec3d level = aim->closing;
      level[2] = 0;
      const double yaw = cv::norm(level) > 1e-6 ? std::atan2(level[0], -level[1]) : 0.0;
      const drivers::Vec3d down{kPi, 0, yaw};
      if (Status s = drivers::in_order({[&] { return holder.jaws.open(0.085); }, [&] { return park(holder); },
                               [&] { return grasper.arm.move(v3(layout_.hanging), down, o_.speed, "hang"); },
                               [&] { return world_.request(0.1, 3).status(); }});
          !s.is_ok())
        return fault(s);
      holder_ = grasper.index;
    }
    return {Event::Grasped, std::string(what) + ", held when pulled taut"};
  }

  // The best usable grasp of this attempt's views so far (`all`: waiting for every view the
  // pipeline still holds): feasible, not at the held corner, and for the second corner not the
  // bottommost corner (the lowest seen this attempt: hung by a corner, the opposite one hangs
  // lowest; the adjacent ones are what the second grasp wants).
  std::optional<Aim> best_aim(int64_t first_view, const Hand& holder, bool second, bool all) {
    if (all) wait_for_view(static_cast<int64_t>(views_.size()) - 1);
    const cv::Vec3d hold_at = holder.at();
    std::lock_guard lock(mutex_);
    std::optional<Aim> best;
    for (int64_t v = first_view; v < static_cast<int64_t>(views_.size()) && !best; ++v) {
      const auto it = plans_.find(views_[static_cast<size_t>(v)].frame);
      if (it == plans_.end()) continue;  // not planned yet, or the pair never reached the graph
      const auto& plan = it->second;
      for (const auto& c : plan.candidates)  // every checked grasp is in the base frame, feasible or not
        if (c.checked) lowest_corner_z_ = std::min(lowest_corner_z_, c.base_position[2]);
      for (const auto& c : plan.candidates) {
        if (!usable(c, hold_at, second)) continue;
        if (!best || c.score > best->score)
          best = Aim{v, cv3(c.base_position), cv::normalize(cv3(c.base_approach)), cv::normalize(cv3(c.base_closing)), c.score};
      }
      // the earliest view with a usable corner: grasped as soon as it is seen
    }
    return best;
  }

  // Takes a picture of `view` with the stereo pair, settled first, and notes its frame number.
  Status look(View view) {
    auto truth = world_.request(0.1, 3, "stereo");
    if (!truth) return truth.status();
    view.frame = truth->frame;
    views_.push_back(view);
    looked_at_ = Clock::now();
    return Status::ok();
  }

  int views_processed(int64_t first_view) {
    std::lock_guard lock(mutex_);
    int n = 0;
    for (size_t v = static_cast<size_t>(first_view); v < views_.size(); ++v) n += graph_.done(views_[v].frame);
    return n;
  }

  // What the graph saw in this attempt's views, for the log: "7 corners in 5 of 16 views, 4
  // placed in 3-D (3 not planar); 4 grasps, 2 cloth, 1 at the held corner".
  std::string seen_since(int64_t first_view) {
    std::lock_guard lock(mutex_);
    std::map<std::string, int> why, unplaced;
    int with = 0, grasps = 0, held = 0, corners = 0, with_corners = 0, placed = 0;
    int unseen = 0;
    for (size_t v = static_cast<size_t>(first_view); v < views_.size(); ++v) {
      const auto it = corners_.find(views_[v].frame);
      if (it == corners_.end()) continue;
      with_corners += it->second.num_corners > 0;
      for (const auto& c : it->second.corners) {
        ++corners;
        if (c.accepted) ++placed;
        else ++unplaced[c.rejected_because];
      }
    }
    for (size_t v = static_cast<size_t>(first_view); v < views_.size(); ++v) {
      if (!graph_.done(views_[v].frame)) ++unseen;
      const auto it = plans_.find(views_[v].frame);
      if (it == plans_.end()) continue;
      with += it->second.num_candidates > 0;
      for (const auto& c : it->second.candidates) {
        ++grasps;
        if (!c.feasible) ++why[c.rejected_because];
        else if (cv::norm(cv3(c.base_position) - hands_[static_cast<size_t>(holder_)].at()) < layout_.held_radius_m) ++held;
      }
    }
    std::string out = std::to_string(corners) + " corners in " + std::to_string(with_corners) + " of " +
                      std::to_string(static_cast<int64_t>(views_.size()) - first_view) + " views, " +
                      std::to_string(placed) + " placed in 3-D";
    for (const auto& [reason, n] : unplaced) out += ", " + std::to_string(n) + " " + reason;
    out += "; " + std::to_string(grasps) + " grasps in " + std::to_string(with) + " views";
    if (unseen) out += "; " + std::to_string(unseen) + " views never reached the graph";
    for (const auto& [reason, n] : why) out += ", " + std::to_string(n) + " " + reason;
    if (held) out += ", " + std::to_string(held) + " at the held corner";
    return out;
  }

  // Feasible, not at the held corner, and for the second corner not the bottommost one.
  bool usable(const graspflow_msgs::grasp_candidate_t& c, const cv::Vec3d& hold_at, bool second) const {
    const cv::Vec3d p = cv3(c.base_position);
    return c.feasible && cv::norm(p - hold_at) >= layout_.held_radius_m && !(second && p[2] < lowest_corner_z_ + 0.04);
  }

  // The latest view's usable grasp nearest `aim`, if within 10 cm of it.
  std::optional<Aim> look_again(const Aim& aim, const Hand& holder, bool second) {
    const int64_t view = static_cast<int64_t>(views_.size()) - 1;
    wait_for_view(view);
    std::lock_guard lock(mutex_);
    const auto it = plans_.find(views_.back().frame);
    if (it == plans_.end()) return std::nullopt;
    std::optional<Aim> best;
    const cv::Vec3d hold_at = holder.at();
    for (const auto& c : it->second.candidates) {
      const cv::Vec3d p = cv3(c.base_position);
      if (usable(c, hold_at, second) && cv::norm(p - aim.position) < 0.10 && (!best || cv::norm(p - aim.position) < cv::norm(best->position - aim.position)))
        best = Aim{view, p, cv::normalize(cv3(c.base_approach)), cv::normalize(cv3(c.base_closing)), c.score};
    }
    return best;
  }

  // Until the graph is done with view `v`, or its pair is known lost (world::LiveGraph::wait_for).
  // Views before the first are done.
  void wait_for_view(int64_t v) {
    if (v >= 0) graph_.wait_for(views_.at(static_cast<size_t>(v)).frame, looked_at_);
  }

  // ---- g-j: untwist and check (source 000 IV para 5) -------------------------------------

  // The wrist turn, fingers down, that closes the jaws along x (towards the stereo pair), so
  // that the held cloth faces the camera: of the two such turns, the one nearer the tool's
  // present orientation (the held patch turns with the tool; the other would add half a turn
  // of twist).
  static double facing_yaw(const Hand& h) {
    const cv::Matx33d now = h.rotation();
    double best = kPi / 2, nearest = 1e9;
    for (const double yaw : {kPi / 2, -kPi / 2}) {
      const cv::Matx33d d = sim::rpy_matrix(kPi, 0, yaw).t() * now;
      const double angle = std::acos(std::clamp((d(0, 0) + d(1, 1) + d(2, 2) - 1) / 2, -1.0, 1.0));
      if (angle < nearest) nearest = angle, best = yaw;
    }
    return best;
  }

  // An angle in (-pi, pi]: the wrists' joint limits are +-180 degrees, and a turn beyond is the
  // same turn the other way.
  static double wrapped(double a) { return std::remainder(a, 2 * kPi); }

  // Both grips level at the hanging place's height, `spread` apart across the camera's view
  // (the left hand at +y), the wrists at yaw_.
  Status hold_apart(double spread, double speed) {
    const cv::Vec3d c = layout_.hanging;
    return move_together({c[0], c[1] + spread / 2, c[2]}, {c[0], c[1] - spread / 2, c[2]}, yaw_, speed, "spread");
  }

  double slip(int hand) const {
    const auto s = hands_[static_cast<size_t>(hand)].jaws.status();
    return s ? s->slip_m : 0.0;
  }

  // Pulls the grips apart from `from` in steps of `step` until either feels the cloth slide in
  // its fingers (the gripper's slip sensor: two grips cannot pull a towel longer than it is,
  // docs/world.md): the spread at which the towel is taut. A step overshoots by at most its
  // length, which the cloth takes up by sliding, half in each grip; the pads are 5 cm long, so
  // the steps are small after the first pull. Refused "dropped" when a grip lets go.
  Result<double> pull_taut(double from, double step) {
    const double base[2] = {slip(0), slip(1)};
    for (double spread = from; spread <= kMaxSpreadM + 1e-9; spread += step) {
      if (Status s = hold_apart(spread, 0.1); !s.is_ok()) return s;
      std::this_thread::sleep_for(std::chrono::milliseconds(250));  // the slip sensor's news (10 Hz)
      for (const Hand& h : hands_)
        if (!felt_holding(h)) return Status::refused("dropped", "the " + h.name + " gripper let go while pulling taut");
      if (slip(0) > base[0] + kSlipFeltM || slip(1) > base[1] + kSlipFeltM) return spread;
    }
    char text[120];
    std::snprintf(text, sizeof text, "pulled %.2f m apart without the cloth sliding in either grip", kMaxSpreadM);
    return Status::refused("never_taut", text);
  }

  // A fresh picture of `camera` (the cloth settled first), as its `eye` channel carries it.
  // Subscribed for this picture only: decoding every full-size image beside the graph's capture
  // would slow the bus's thread, and a slow reader loses eyes to a full socket buffer.
  Result<cv::Mat> picture(const std::string& camera, const std::string& eye = "") {
    {
      std::lock_guard lock(mutex_);
      picture_.reset();
    }
    const std::string channel = world::image_channel(o_.world, camera, eye);
    const bus::LcmBus::Subscription subscribed = lcm_->subscribe<graspflow_msgs::image_t>(
        channel, [this](const graspflow_msgs::image_t& m, const bus::LcmBus::Received&) {
          std::lock_guard lock(mutex_);
          picture_ = m;
        });
    auto truth = world_.request(0.1, 3, camera);
    if (!truth) return truth.status();
    graspflow_msgs::image_t message;
    bool got = false;
    for (int i = 0; i < 250 && !got; ++i) {
      {
        std::lock_guard lock(mutex_);
        got = picture_ && picture_->header.seq == truth->frame;
        if (got) message = *picture_;
      }
      if (!got) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (!got) return Status::error("no image of frame " + std::to_string(truth->frame) + " on " + channel + " within 5 s of the picture");
    auto image = vision::from_message(message);
    if (!image) return Status::error(channel + ": " + image.message());
    return image->bgr;
  }

  // The foreground of a fresh picture of the stereo pair's left eye (the chroma key against the
  // hanging area's green); the picture in `bgr`.
  Result<cv::Mat> left_eye_foreground(cv::Mat& bgr) {
    auto image = picture("stereo", "LEFT");
    if (!image) return image.status();
    bgr = *image;
    return vision::ChromaKeySegment::key(bgr, vision::ChromaKeySegment::Settings{});
  }

  // The cell's camera `name` (its left eye) as calibrated, for images of `size`.
  Result<PinholeView> camera_view(const std::string& name, const cv::Size& size) const {
    const world::CameraSpec* found = layout_.cell.camera(name);
    if (!found) return Status::error("the cell has no " + name + " camera");
    const world::CameraSpec& cam = *found;
    PinholeView v;
    v.position = world::optical_to_cell(cam, {0, 0, 0});
    for (int axis = 0; axis < 3; ++axis) {
      cv::Vec3d e(0, 0, 0);
      e[axis] = 1;
      const cv::Vec3d column = world::optical_to_cell(cam, e) - v.position;
      for (int r = 0; r < 3; ++r) v.rotation(r, axis) = column[r];
    }
    v.focal_px = cam.focal_px * size.width / cam.size.width;
    v.cx = size.width / 2.0;
    v.cy = size.height / 2.0;
    return v;
  }

  struct Check {
    double spread = 0;
    HangingRectangle fit;
    /// The untwisting objective for one side (0 left, 1 right): source 000's linear combination
    /// of the spread when taut and the depth that side hangs to, with equal weights.
    double objective(int side) const { return spread + (side == 0 ? fit.left_hang_m : fit.right_hang_m); }
  };

  // Pulled taut from `from`, looked at, the rectangle fitted.
  Result<Check> check(double from, double step) {
    auto taut = pull_taut(from, step);
    if (!taut) return taut.status();
    cv::Mat image;
    auto mask = left_eye_foreground(image);
    if (!mask) return mask.status();
    const double table_top = std::max(layout_.cell.pile.centre[2], layout_.cell.folding.centre[2]);
    auto view = camera_view("stereo", mask->size());
    if (!view) return view.status();
    const PinholeView& eye = *view;
    auto fit = fit_hanging_rectangle(*mask, eye, hands_[0].at(), hands_[1].at(), table_top + 0.03);
    if (!fit) return fit.status();
    ++result_.untwist_checks;
    if (!o_.pictures.empty()) {
      draw_hanging_fit(image, *mask, eye, *fit, hands_[0].at(), hands_[1].at());
      const std::string path = o_.pictures + "/untwist-" + std::to_string(result_.untwist_checks) + ".jpg";
      if (!cv::imwrite(path, image)) log_note("cannot write " + path);
    }
    return Check{*taut, *fit};
  }

  std::pair<Event, std::string> untwist() {
    if (auto d = dropped("no longer holds the towel")) return *d;
    yaw_ = {facing_yaw(hands_[0]), facing_yaw(hands_[1])};
    // Repeated pulls, eased off in between, bring the towel to a low-energy configuration
    // (source 000: "a dynamic maneuver in which the towel is repeatedly pulled taut").
    double spread = kStartSpreadM;
    if (Status s = hold_apart(spread, o_.speed); !s.is_ok()) return fault(s);
    for (int pull = 0; pull < 2; ++pull) {
      auto taut = pull_taut(pull == 0 ? kStartSpreadM : std::max(kStartSpreadM, spread - 0.05), pull == 0 ? 0.02 : 0.01);
      if (!taut) return untwist_failed(taut.status());
      spread = *taut;
      if (Status s = hold_apart(std::max(kStartSpreadM, spread - 0.15), 0.3); !s.is_ok()) return fault(s);
    }
    // The local search over each side's wrist roll, 45 degrees at a time, for the turn that
    // maximises that side's objective; a side whose first turn either way does not help stays.
    auto first = check(std::max(kStartSpreadM, spread - 0.03), 0.005);
    if (!first) return untwist_failed(first.status());
    Check best = *first;
    // A towel that fits its rectangle well and hangs as deep at both sides is not twisted: the
    // search would only pull it taut again (and each pull slides it a little in the grips).
    const bool untwisted = best.fit.iou >= kUntwistedIou && std::abs(best.fit.left_hang_m - best.fit.right_hang_m) <= 0.02;
    std::string searched = untwisted ? "not twisted: no search" : "";
    for (int side = 0; side < 2 && !untwisted; ++side) {
      int turned = 0;
      for (const int dir : {1, -1}) {
        for (int k = 0; k < 3 && result_.untwist_checks < kMaxChecks; ++k) {
          if (Status s = hold_apart(std::max(kStartSpreadM, best.spread - 0.04), 0.1); !s.is_ok()) return fault(s);
          yaw_[static_cast<size_t>(side)] = wrapped(yaw_[static_cast<size_t>(side)] + dir * kPi / 4);
          auto c = check(std::max(kStartSpreadM, best.spread - 0.03), 0.005);
          if (!c) return untwist_failed(c.status());
          if (c->objective(side) > best.objective(side) + 0.01) {
            best = *c;
            turned += dir * 45;
            continue;
          }
          yaw_[static_cast<size_t>(side)] = wrapped(yaw_[static_cast<size_t>(side)] - dir * kPi / 4);
          break;
        }
        if (turned != 0) break;
      }
      searched += std::string(side == 0 ? "left" : ", right") + " turned " + std::to_string(turned) + " deg";
    }
    // Where the search ended: the wrists at their best turns, pulled taut once more.
    std::optional<Check> last = best;
    if (!untwisted) {
      if (Status s = hold_apart(std::max(kStartSpreadM, best.spread - 0.04), 0.1); !s.is_ok()) return fault(s);
      auto again = check(std::max(kStartSpreadM, best.spread - 0.03), 0.005);
      if (!again) return untwist_failed(again.status());
      last = *again;
    }
    const HangingRectangle& fit = last->fit;
    towel_length_ = fit.height_m;
    const std::string what = fit.str() + " (" + searched + ", " + std::to_string(result_.untwist_checks) + " checks)";
    const bool poor = fit.iou < kMinFitIou;
    const bool short_side = fit.width_m <= fit.height_m;
    score_check(poor, short_side, fit);
    if (poor) {
      // Source 000: "the corner grasping is re-attempted".
      if (Status s = let_go_of_second_corner(); !s.is_ok()) return fault(s);
      char text[80];
      std::snprintf(text, sizeof text, ": the rectangle fits poorly (at least %.2f)", kMinFitIou);
      return {Event::MisGrasp, what + text};
    }
    return {short_side ? Event::ShortSideHeld : Event::LongSideHeld, what};
  }

  // A mis-grasp: the second corner's grip lets go and parks, and the towel hangs from the first
  // one, brought back to the hanging place for the corner search.
  Status let_go_of_second_corner() {
    Hand& second = hands_[static_cast<size_t>(1 - holder_)];
    Hand& first = hands_[static_cast<size_t>(holder_)];
    return drivers::in_order({[&] { return second.jaws.open(0.085); }, [&] { return park(second); },
                     [&] { return first.arm.move(v3(layout_.hanging), {kPi, 0, yaw_[static_cast<size_t>(holder_)]}, o_.speed, "hang"); }});
  }

  // A pull that lost the towel ends the untwist as the towel dropped; any other failure (a
  // towel that never goes taut, no picture, a silhouette too small) is a mis-grasp to be
  // grasped again, as a poor fit is.
  std::pair<Event, std::string> untwist_failed(const Status& s) {
    if (s.reason() == "dropped") return {Event::TowelDropped, s.message()};
    if (s.reason().empty()) return fault(s);
    if (Status m = let_go_of_second_corner(); !m.is_ok()) return fault(m);
    score_check(true, false, HangingRectangle{});
    return {Event::MisGrasp, s.message()};
  }

  static constexpr double kStartSpreadM = 0.2;   ///< a 32 cm side held 3.5 cm in from each corner is 25 cm
  static constexpr double kMaxSpreadM = 1.0;     ///< the longest side (78 cm) and then some
  static constexpr double kSlipFeltM = 0.001;
  static constexpr int kMaxChecks = 8;           ///< pulls of the search: each slides the cloth a little
  static constexpr double kMinFitIou = 0.8;
  static constexpr double kUntwistedIou = 0.9;
  static constexpr double kFoldPastM = 0.05;  ///< how far past the mirror images a fold lets go
  /// How far in from a corner seen on the table a grasp closes, along the corner's bisector. At
  /// 3 cm the regrasp after the first fold closed on the lower layer only (by the world's truth):
  /// that fold leaves the upper layer's corner 2 to 5 cm short of the lower one's, and the
  /// rectangle seen from above has the lower one's.
  static constexpr double kTableGraspInM = 0.065;

  // ---- k-o: on the folding table (source 000 IV para 6) ----------------------------------------

  // Both arms at once, fingers down at their wrist turns `yaw`, each arm's commands on its own
  // thread, so that a towel held between them is carried, not pulled: one arm after the other
  // would stretch it (and slide it in the grips) or let it sag.
  Status move_together(const cv::Vec3d& left, const cv::Vec3d& right, const std::array<double, 2>& yaw, double speed,
                       const char* phase) {
    Status right_done = Status::ok();
    std::thread other([&] { right_done = hands_[1].arm.move(v3(right), {kPi, 0, yaw[1]}, speed, phase); });
    const Status left_done = hands_[0].arm.move(v3(left), {kPi, 0, yaw[0]}, speed, phase);
    other.join();
    return left_done.is_ok() ? right_done : left_done;
  }

  // Through `waypoints` (left, right), both arms at once.
  Status path_together(const std::vector<std::pair<cv::Vec3d, cv::Vec3d>>& waypoints, const std::array<double, 2>& yaw,
                       double speed, const char* phase) {
    for (const auto& [left, right] : waypoints)
      if (Status s = move_together(left, right, yaw, speed, phase); !s.is_ok()) return s;
    return Status::ok();
  }

  // Where the towel lies on the folding table, from the top camera: the pixels that are not the
  // table's colour (as lit), the background's or the robot's hands, carried onto the table's
  // plane, inside its top; their largest connected part (5 mm cells, closed over a pattern's
  // stripes), and the rectangle of least area around it (cv::minAreaRect). Source 000 uses
  // segmentation, stereo and the table's known plane; the known plane does what stereo would here.
  struct OnTable {
    std::array<cv::Vec2d, 4> corners;  ///< x, y in the cell's frame
    double area_m2 = 0;                ///< of the cloth seen, not of the rectangle
    cv::Vec2d size;                    ///< the rectangle's sides
  };
  Result<OnTable> towel_on_table() {
    auto image = picture("top");
    if (!image) return image.status();
    const cv::Mat& bgr = *image;
    auto view = camera_view("top", bgr.size());
    if (!view) return view.status();
    const PinholeView& eye = *view;
    const world::TableSpec& table = layout_.cell.folding;
    const double top = table.centre[2], cell = 0.005;
    const cv::Vec2d low(table.centre[0] - table.size[0] / 2, table.centre[1] - table.size[1] / 2);
    cv::Mat grid(static_cast<int>(table.size[1] / cell), static_cast<int>(table.size[0] / cell), CV_8U, cv::Scalar(0));
    const cv::Mat not_green = vision::ChromaKeySegment::key(bgr, vision::ChromaKeySegment::Settings{});  // the floor is the green
    const auto on_table = [&](int x, int y) {
      const cv::Vec3d ray = eye.rotation * cv::Vec3d((x - eye.cx) / eye.focal_px, (y - eye.cy) / eye.focal_px, 1);
      return ray[2] < -1e-6 ? cv::Vec3d(eye.position + ray * ((top - eye.position[2]) / ray[2])) : cv::Vec3d(-1e9, -1e9, 0);
    };
    // The table's colour as lit, from a band 1 to 4 cm inside its edges (the cloth covers little
    // of it): the median of each channel. The light shades the top evenly, not the colour it is
    // painted.
    std::array<std::vector<uchar>, 3> band;
    for (int y = 0; y < bgr.rows; y += 2)
      for (int x = 0; x < bgr.cols; x += 2) {
        const cv::Vec3d p = on_table(x, y);
        const double inside = std::min({p[0] - low[0], low[0] + table.size[0] - p[0], p[1] - low[1], low[1] + table.size[1] - p[1]});
        if (inside < 0.01 || inside > 0.04 || !not_green.at<uchar>(y, x)) continue;
        for (int k = 0; k < 3; ++k) band[static_cast<size_t>(k)].push_back(bgr.at<cv::Vec3b>(y, x)[k]);
      }
    if (band[0].size() < 100) return Status::error("the top camera does not see the folding table's edges");
    cv::Vec3d table_colour;
    for (int k = 0; k < 3; ++k) {
      auto& b = band[static_cast<size_t>(k)];
      std::nth_element(b.begin(), b.begin() + static_cast<long>(b.size() / 2), b.end());
      table_colour[k] = b[b.size() / 2];
    }
    // The robot's own hands, where its kinematics put them: their fingers and wrists, 7 cm
    // about a line from the tool point 30 cm up, are not cloth.
    cv::Mat hands(bgr.size(), CV_8U, cv::Scalar(0));
    for (const Hand& h : hands_) {
      const cv::Vec3d tool = h.at();
      const auto pixel = [&](const cv::Vec3d& p, double& radius) {
        const cv::Vec3d o = eye.rotation.t() * (p - eye.position);
        radius = eye.focal_px * 0.07 / std::max(o[2], 0.05);
        return cv::Point(static_cast<int>(eye.focal_px * o[0] / o[2] + eye.cx), static_cast<int>(eye.focal_px * o[1] / o[2] + eye.cy));
      };
      double r0 = 0, r1 = 0;
      const cv::Point a = pixel(tool, r0), b = pixel(tool + cv::Vec3d(0, 0, 0.3), r1);
      cv::line(hands, a, b, cv::Scalar(255), static_cast<int>(2 * std::max(r0, r1)));
      cv::circle(hands, a, static_cast<int>(r0), cv::Scalar(255), cv::FILLED);
    }
    for (int y = 0; y < bgr.rows; ++y)
      for (int x = 0; x < bgr.cols; ++x) {
        const cv::Vec3b c = bgr.at<cv::Vec3b>(y, x);
        if (!not_green.at<uchar>(y, x) || hands.at<uchar>(y, x) || cv::norm(cv::Vec3d(c[0], c[1], c[2]) - table_colour) < 30) continue;
        const cv::Vec3d p = on_table(x, y);
        const int gx = static_cast<int>((p[0] - low[0]) / cell), gy = static_cast<int>((p[1] - low[1]) / cell);
        if (gx >= 0 && gy >= 0 && gx < grid.cols && gy < grid.rows) grid.at<uchar>(gy, gx) = 255;
      }
    cv::morphologyEx(grid, grid, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_ELLIPSE, {7, 7}));
    cv::Mat labels, stats, centroids;
    const int n = cv::connectedComponentsWithStats(grid, labels, stats, centroids, 8, CV_32S);
    int largest = 0;
    for (int l = 1; l < n; ++l)
      if (largest == 0 || stats.at<int>(l, cv::CC_STAT_AREA) > stats.at<int>(largest, cv::CC_STAT_AREA)) largest = l;
    const double area = largest ? stats.at<int>(largest, cv::CC_STAT_AREA) * cell * cell : 0.0;
    if (area < 0.02)
      return Status::refused("not_found", "the top camera sees " + std::to_string(static_cast<int>(area * 1e4)) +
                                              " cm2 of cloth on the folding table (at least 200)");
    std::vector<cv::Point2f> points;
    for (int y = 0; y < grid.rows; ++y)
      for (int x = 0; x < grid.cols; ++x)
        if (labels.at<int>(y, x) == largest)
          points.emplace_back(static_cast<float>(low[0] + (x + 0.5) * cell), static_cast<float>(low[1] + (y + 0.5) * cell));
    const cv::RotatedRect box = cv::minAreaRect(points);
    cv::Point2f corners[4];
    box.points(corners);
    OnTable seen;
    for (int k = 0; k < 4; ++k) seen.corners[static_cast<size_t>(k)] = {corners[k].x, corners[k].y};
    seen.area_m2 = area;
    seen.size = {cv::norm(seen.corners[0] - seen.corners[1]), cv::norm(seen.corners[1] - seen.corners[2])};
    if (!o_.pictures.empty()) {  // the rectangle drawn on the picture, for people
      cv::Mat shown = bgr.clone();
      std::vector<cv::Point> drawn;
      for (const cv::Vec2d& c : seen.corners) {
        const cv::Vec3d o = eye.rotation.t() * (cv::Vec3d(c[0], c[1], top) - eye.position);
        drawn.emplace_back(static_cast<int>(eye.focal_px * o[0] / o[2] + eye.cx), static_cast<int>(eye.focal_px * o[1] / o[2] + eye.cy));
      }
      cv::polylines(shown, std::vector<std::vector<cv::Point>>{drawn}, true, cv::Scalar(0, 255, 255), 2, cv::LINE_AA);
      const std::string path = o_.pictures + "/table-" + std::to_string(++table_pictures_) + ".jpg";
      if (!cv::imwrite(path, shown)) log_note("cannot write " + path);
    }
    return seen;
  }

  // A hand out of the top camera's view of the folding table (the left start is above it).
  Status clear_of_table(Hand& h) {
    const cv::Vec3d at = h.at();
    const cv::Vec3d rpy = sim::rpy_of(h.rotation());
    const cv::Vec3d away = h.index == 0 ? cv::Vec3d(0.3, 0.05, 1.4) : h.start;
    return drivers::in_order({[&] { return h.arm.move(v3({at[0], at[1], std::max(at[2], layout_.cell.folding.centre[2] + 0.2)}),
                                               {rpy[0], rpy[1], rpy[2]}, o_.speed, "up"); },
                     [&] { return h.arm.move(v3(away), {kPi, 0, 0}, o_.speed, "clear"); }});
  }

  // Lays the towel held by its side between the grips along the folding table, `along` (from
  // the side held to the far one; the grips keep their sides): lifted straight up to the
  // hanging height, carried over the table's far part, lowered until its foot is at the table,
  // then drawn back and down so that it lies from its foot on, centred on the table (source 000
  // pulls it across the table's edge; laid down this way it is spread the same, and stays on
  // the table).
  std::pair<Event, std::string> lay_on_table(double length, const cv::Vec2d& along) {
    const world::TableSpec& t = layout_.cell.folding;
    const double top = t.centre[2];
    const cv::Vec3d a = hands_[0].at(), b = hands_[1].at();
    const double spread = std::max(kStartSpreadM, cv::norm(a - b) - 0.01);
    length = std::clamp(length, 0.2, std::min(t.size[0], t.size[1]) - 0.06);
    // Across the lay, the side the left hand is on now.
    cv::Vec2d side(-along[1], along[0]);
    if ((cv::Vec2d(a[0] - b[0], a[1] - b[1])).dot(side) < 0) side = -side;
    const cv::Vec2d centre(t.centre[0], t.centre[1]);
    const auto grips = [&](double from_centre, double z) {  // from_centre: along the lay, from the table's middle
      const cv::Vec2d mid = centre + along * from_centre;
      const cv::Vec2d l = mid + side * (spread / 2), r = mid - side * (spread / 2);
      return std::pair<cv::Vec3d, cv::Vec3d>{{l[0], l[1], z}, {r[0], r[1], z}};
    };
    const double high = layout_.hanging[2];
    std::vector<std::pair<cv::Vec3d, cv::Vec3d>> path = {
        {{a[0], a[1], std::max(a[2], high)}, {b[0], b[1], std::max(b[2], high)}},
        grips(length / 2, high),
        grips(length / 2, std::min(high, top + 0.03 + length))};
    for (int k = 1; k <= 8; ++k) {
      const double laid = length * k / 8;  // laid down so far; the rest hangs
      path.push_back(grips(length / 2 - laid, top + 0.03 + (length - laid)));
    }
    if (Status s = path_together(path, yaw_, 0.15, "lay"); !s.is_ok()) return fault(s);
    if (auto d = dropped("let go while laying the towel down")) return *d;
    if (auto settled = world_.request(0.1, 3); !settled) return fault(settled.status());
    const cv::Vec2d far = centre + along * (length / 2), near = centre - along * (length / 2);
    char text[160];
    std::snprintf(text, sizeof text, "laid along the folding table from (%.2f, %.2f) to (%.2f, %.2f) m, %.2f m wide", far[0],
                  far[1], near[0], near[1], spread);
    return {Event::Spread, text};
  }

  std::pair<Event, std::string> spread() {
    if (auto d = dropped("no longer holds the towel")) return *d;
    return lay_on_table(towel_length_, {1, 0});  // lengthwise along x, the held side nearest the robot
  }

  // Held by a long side: laid on the table, let go, and picked up again by the two corners of a
  // short side (its right-hand one), carried back to the hanging place: from there the folding
  // goes on as if the short side had been held.
  std::pair<Event, std::string> spread_long() {
    if (auto d = dropped("no longer holds the towel")) return *d;
    const double held = cv::norm(hands_[0].at() - hands_[1].at());
    auto laid = lay_on_table(towel_length_, {1, 0});
    if (laid.first != Event::Spread) return laid;
    std::array<cv::Vec2d, 2> corners;
    if (Status grasped = grasp_on_table(corners); !grasped.is_ok()) {
      if (grasped.reason() == "missed") return {Event::TowelDropped, grasped.message()};
      return fault(grasped);
    }
    // Up, the towel hanging from its short side, to the hanging place.
    const double spread = cv::norm(hands_[0].at() - hands_[1].at());
    const cv::Vec3d c = layout_.hanging;
    if (Status s = path_together({{hands_[0].at() + cv::Vec3d(0, 0, 0.3), hands_[1].at() + cv::Vec3d(0, 0, 0.3)},
                                  {{c[0], c[1] + spread / 2, c[2]}, {c[0], c[1] - spread / 2, c[2]}}},
                                 yaw_, 0.15, "hang");
        !s.is_ok())
      return fault(s);
    towel_length_ = held;  // the long side now hangs down
    char text[120];
    std::snprintf(text, sizeof text, "regrasped by a short side (%.2f m apart), the %.2f m side hanging", spread, held);
    return {Event::Regrasped, text};
  }

  // Lets go of the towel on the table, the hands out of the camera's way, then grasps the two
  // corners of its right-hand side (least y: the short side of a towel laid lengthwise, a side
  // of a folded one) from above, a hand each (the left the one of greater x), the jaws closing
  // along each corner's bisector kTableGraspInM in from its tip, and lifts them 5 cm. Refused
  // "missed" when the towel is not seen or a hand comes up empty. The corners grasped, in
  // `grasped`; the towel as seen, in regrasped_on_.
  Status grasp_on_table(std::array<cv::Vec2d, 2>& grasped) {
    const double top = layout_.cell.folding.centre[2];
    for (Hand& h : hands_)
      if (Status s = drivers::in_order({[&] { return h.jaws.open(0.085); }, [&] { return clear_of_table(h); }}); !s.is_ok()) return s;
    auto seen = towel_on_table();
    if (!seen) return Status::refused("missed", "the towel is no longer seen on the table: " + seen.message());
    regrasped_on_ = *seen;
    cv::Vec2d middle(0, 0);
    for (const cv::Vec2d& c : seen->corners) middle += c / 4;
    std::array<cv::Vec2d, 4> by_y = seen->corners;
    std::sort(by_y.begin(), by_y.end(), [](const cv::Vec2d& p, const cv::Vec2d& q) { return p[1] < q[1]; });
    const std::array<cv::Vec2d, 2> corners =
        by_y[0][0] >= by_y[1][0] ? std::array<cv::Vec2d, 2>{by_y[0], by_y[1]} : std::array<cv::Vec2d, 2>{by_y[1], by_y[0]};
    grasped = corners;
    std::array<cv::Vec3d, 2> at;
    for (size_t i = 0; i < 2; ++i) {
      const cv::Vec2d in = cv::normalize(middle - corners[i]);
      const cv::Vec2d g = corners[i] + in * kTableGraspInM;
      at[i] = {g[0], g[1], top + 0.004};
      // Tool y = (sin yaw, -cos yaw): along the bisector.
      yaw_[i] = std::atan2(in[0], -in[1]);
    }
    if (Status s = path_together({{at[0] + cv::Vec3d(0, 0, 0.12), at[1] + cv::Vec3d(0, 0, 0.12)}, {at[0], at[1]}}, yaw_, 0.15,
                                 "grasp");
        !s.is_ok())
      return s;
    for (Hand& h : hands_)
      if (Status s = h.jaws.close(20); !s.is_ok()) return s;
    if (Status s = move_together(at[0] + cv::Vec3d(0, 0, 0.05), at[1] + cv::Vec3d(0, 0, 0.05), yaw_, 0.1, "lift"); !s.is_ok())
      return s;
    for (const Hand& h : hands_)
      if (!felt_holding(h)) return Status::refused("missed", "the " + h.name + " gripper came up from the table empty");
    return Status::ok();
  }

  // The way a fold carries the held side: square to the line between the grips (the side they
  // hold), towards `towards`. Taken from the picture's rectangle instead, a few centimetres'
  // error in its middle turned the fold askew and dragged the towel along the table.
  cv::Vec2d across_from_grips(const cv::Vec2d& towards) const {
    const cv::Vec3d a = hands_[0].at(), b = hands_[1].at();
    cv::Vec2d across = cv::normalize(cv::Vec2d(-(b[1] - a[1]), b[0] - a[0]));
    const cv::Vec2d mid((a[0] + b[0]) / 2, (a[1] + b[1]) / 2);
    if ((towards - mid).dot(across) < 0) across = -across;
    return across;
  }

  // Carries the held corners across the fold line (through `line_point`, square to `across`,
  // the way the corners go) in a half ellipse to their mirror images, lowers and lets go, the
  // hands then out of the way: a fold.
  Status fold_over(const cv::Vec2d& line_point, const cv::Vec2d& across) {
    const double top = layout_.cell.folding.centre[2];
    std::array<cv::Vec3d, 2> from{hands_[0].at(), hands_[1].at()};
    // Up first, as high as half the way to the fold, so that the cloth hangs from the grips
    // before they go over: a held side drawn across the table pushes the whole towel ahead of
    // it. Then over the fold line, and down onto the mirror images.
    std::array<double, 2> reach{0, 0};
    std::array<cv::Vec2d, 2> on_line, start;
    for (size_t i = 0; i < 2; ++i) {
      start[i] = {from[i][0], from[i][1]};
      const double d = (start[i] - line_point).dot(across);  // negative: before the line
      on_line[i] = start[i] - across * d;
      reach[i] = std::abs(d);
    }
    const double high = top + 0.03 + 0.5 * std::max(reach[0], reach[1]);
    std::vector<std::pair<cv::Vec3d, cv::Vec3d>> arc;
    const auto at = [&](size_t i, double along, double z) {  // along: -1 at the start, 0 over the line, 1 at the mirror
      const cv::Vec2d xy = on_line[i] + across * (along * reach[i]);
      return cv::Vec3d(xy[0], xy[1], z);
    };
    arc.push_back({at(0, -1, high), at(1, -1, high)});
    for (const double along : {-0.5, 0.0})
      arc.push_back({at(0, along, high), at(1, along, high)});
    // Down past the mirror images, in the air: a layer let down from above ripples and its edge
    // fell 6 to 7 cm short of the far corners; drawn on along the table instead, the grips
    // dragged the layer below with it.
    const double past = 1 + kFoldPastM / std::max(0.05, std::min(reach[0], reach[1]));
    for (const double along : {0.5, past}) {
      const double z = top + 0.02 + (high - top - 0.02) * std::max(0.0, 1 - along);
      arc.push_back({at(0, along, z), at(1, along, z)});
    }
    ++folds_, fold_pictures_ = 0;
    for (size_t k = 0; k < arc.size(); ++k) {
      if (Status s = move_together(arc[k].first, arc[k].second, yaw_, 0.15, "fold"); !s.is_ok()) return s;
      picture_truth(across, "arc " + std::to_string(k + 1) + " of " + std::to_string(arc.size()));
    }
    if (Status s = move_together(arc.back().first - cv::Vec3d(0, 0, 0.012), arc.back().second - cv::Vec3d(0, 0, 0.012), yaw_, 0.05, "place");
        !s.is_ok())
      return s;
    for (Hand& h : hands_)
      if (Status s = h.jaws.open(0.085); !s.is_ok()) return s;
    if (Status s = move_together(arc.back().first + cv::Vec3d(0, 0, 0.1), arc.back().second + cv::Vec3d(0, 0, 0.1), yaw_, 0.1, "away");
        !s.is_ok())
      return s;
    for (Hand& h : hands_)
      if (Status s = clear_of_table(h); !s.is_ok()) return s;
    if (auto settled = world_.request(0.1, 3); !settled) return settled.status();
    picture_truth(across, "let go and settled");
    return Status::ok();
  }

  // With --pictures: the first towel as the world's truth has it now, from above and from the
  // side along `side_axis`, to DIR/fold-F-K.png (fold F, picture K of it). For people finding
  // out where a fold goes wrong; the procedure never sees it.
  void picture_truth(const cv::Vec2d& side_axis, const std::string& when) {
    if (o_.pictures.empty()) return;
    auto truth = world_.request(0, 0);
    if (!truth || truth->num_towels == 0) return;
    const world::TableSpec& table = layout_.cell.folding;
    TruthView view;
    view.low = {table.centre[0] - table.size[0] / 2, table.centre[1] - table.size[1] / 2};
    view.high = {table.centre[0] + table.size[0] / 2, table.centre[1] + table.size[1] / 2};
    view.floor_z = table.centre[2] - 0.02;
    view.ceiling_z = table.centre[2] + 0.38;
    view.side_axis = side_axis;
    const std::string path =
        o_.pictures + "/fold-" + std::to_string(folds_) + "-" + std::to_string(++fold_pictures_) + ".png";
    const std::string caption = "fold " + std::to_string(folds_) + ", " + when + " (the world's truth)";
    if (!cv::imwrite(path, draw_towel_truth(truth->towels[0], view, caption))) log_note("cannot write " + path);
  }

  // l: the towel laid along the table by the spread, its held side nearest the robot.
  std::pair<Event, std::string> first_fold() { return fold_laid_towel(); }

  // The towel laid along the table, the side held nearest the grips: found by the top camera
  // (or as `before` saw it), its held side carried across the line halfway to its far edge onto
  // the far corners.
  std::pair<Event, std::string> fold_laid_towel(const OnTable* before = nullptr) {
    auto seen = before ? Result<OnTable>(*before) : towel_on_table();
    if (!seen) {
      if (seen.status().reason() != "not_found") return fault(seen.status());
      return {Event::CornersNotFound, seen.message()};
    }
    // The far edge: the two rectangle corners farthest from the grips' middle.
    const cv::Vec3d mid3 = (hands_[0].at() + hands_[1].at()) / 2;
    const cv::Vec2d mid(mid3[0], mid3[1]);
    std::array<cv::Vec2d, 4> c = seen->corners;
    std::sort(c.begin(), c.end(), [&](const cv::Vec2d& a, const cv::Vec2d& b) { return cv::norm(a - mid) < cv::norm(b - mid); });
    const cv::Vec2d near_edge = (c[0] + c[1]) / 2, far_edge = (c[2] + c[3]) / 2;
    if (cv::norm(far_edge - near_edge) < 0.15) return {Event::CornersNotFound, "the towel on the table is under 15 cm long"};
    if (Status s = fold_over((near_edge + far_edge) / 2, across_from_grips(far_edge)); !s.is_ok()) return fault(s);
    char text[160];
    std::snprintf(text, sizeof text, "the held side carried onto the far corners, (%.2f, %.2f) and (%.2f, %.2f), %.2f m away",
                  c[2][0], c[2][1], c[3][0], c[3][1], cv::norm(far_edge - near_edge));
    return {Event::Folded, text};
  }

  // m: the folded towel grasped again by the two corners of its right-hand side.
  std::pair<Event, std::string> regrasp() {
    std::array<cv::Vec2d, 2> c;
    if (Status s = grasp_on_table(c); !s.is_ok()) {
      if (s.reason() == "missed") return {Event::Missed, s.message()};
      return fault(s);
    }
    char text[120];
    std::snprintf(text, sizeof text, "the folded towel's corners at (%.2f, %.2f) and (%.2f, %.2f) held", c[0][0], c[0][1], c[1][0],
                  c[1][1]);
    return {Event::Regrasped, text};
  }

  // n: the folded towel, held by two corners of a side, folded again across that side where it
  // lies, its fold line taken from the picture the regrasp was aimed by (the hands then out of
  // view; seen with the side held up, the rectangle lost the lifted cloth and the fold reached
  // 15 cm too far). Lifted and laid down again first, as the first fold's towel is, the
  // once-folded towel hung from the side square to its crease let its layers slide apart (by
  // the world's truth, the far corners came down 13 to 16 cm short and 12 cm apart). What is
  // still wrong (docs/folding.md, seen in --pictures' fold-2-K.png): as the held side turns
  // over, the upper layer of the half it is to land on swings about the crease end, 20 to 25 cm
  // at its far corners; the cloth's layers slide on each other without friction.
  std::pair<Event, std::string> second_fold() {
    if (auto d = dropped("no longer holds the towel")) return *d;
    if (!regrasped_on_) return {Event::TowelDropped, "no picture of the folded towel from the regrasp"};
    auto folded = fold_laid_towel(&*regrasped_on_);
    if (folded.first == Event::CornersNotFound) return {Event::TowelDropped, folded.second};
    return folded;
  }

  // o: in the cell the folding table is the stack: the towel folded there stays, and what the
  // top camera sees of it is said.
  std::pair<Event, std::string> stack() {
    auto seen = towel_on_table();
    if (!seen) return {Event::Stacked, "nothing seen on the stack: " + seen.message()};
    char text[120];
    std::snprintf(text, sizeof text, "on the stack, %.2f x %.2f m seen from above", seen->size[0], seen->size[1]);
    return {Event::Stacked, text};
  }

  // ---- recovery ----------------------------------------------------------------------------

  std::pair<Event, std::string> drop_to_pile() {
    const world::TableSpec& pile = layout_.cell.pile;
    const cv::Vec3d over(pile.centre[0], pile.centre[1], pile.centre[2] + 0.5);
    for (Hand& h : hands_)
      if (h.holding())
        if (Status s = drivers::in_order({[&] { return h.arm.move(v3(over), {kPi, 0, 0}, o_.speed, "over the pile"); },
                                 [&] { return h.jaws.open(0.085); }});
            !s.is_ok())
          return fault(s);
    for (Hand& h : hands_)
      if (Status s = drivers::in_order({[&] { return h.jaws.open(0.085); }, [&] { return park(h); }}); !s.is_ok()) return fault(s);
    if (auto settled = world_.request(0.1, 4); !settled) return fault(settled.status());
    return {Event::Dropped, "the towel let fall over the pile"};
  }

  // ---- motions -------------------------------------------------------------------------------

  // A motion the cell refused, or a world that stopped answering: the trial cannot go on.
  std::pair<Event, std::string> fault(const Status& s) {
    faulted_ = true;
    result_.stopped = "the cell failed: " + s.message();
    return {Event::Dropped, s.message()};
  }

  // The towel dropped, saying which gripper `did` so, when a hand no longer feels it; nothing
  // while both do (both hands hold it from the untwist to the second fold).
  std::optional<std::pair<Event, std::string>> dropped(const std::string& did) {
    for (const Hand& h : hands_)
      if (!felt_holding(h)) return std::pair<Event, std::string>{Event::TowelDropped, "the " + h.name + " gripper " + did};
    return std::nullopt;
  }

  // A failed grasp: the jaws open and the arm backs off to its place.
  std::pair<Event, std::string> retreat(Hand& h, std::pair<Event, std::string> outcome) {
    if (Status s = drivers::in_order({[&] { return h.jaws.open(0.085); }, [&] { return park(h); }}); !s.is_ok()) return fault(s);
    return outcome;
  }

  Status park(Hand& h) {
    if (cv::norm(h.at() - h.start) < 0.01) return Status::ok();
    // Up first, then over: a hand under the hanging towel does not drag through it.
    const cv::Vec3d at = h.at();
    const cv::Vec3d rpy = sim::rpy_of(h.rotation());
    return drivers::in_order({[&] { return h.arm.move(v3({at[0] - 0.15, at[1], at[2]}), {rpy[0], rpy[1], rpy[2]}, o_.speed, "back off"); },
                     [&] { return h.arm.move(v3(h.start), {kPi, 0, 0}, o_.speed, "park"); }});
  }

  // Source 000 shakes the towel before each attempt, so that it hangs freely.
  Status shake(Hand& h) {
    const cv::Vec3d at = h.at();
    const cv::Vec3d rpy = sim::rpy_of(h.rotation());
    const drivers::Vec3d r{rpy[0], rpy[1], rpy[2]};
    return drivers::in_order({[&] { return h.arm.move(v3(at + cv::Vec3d(0, 0, 0.06)), r, 0.5, "shake"); },
                     [&] { return h.arm.move(v3(at), r, 0.5, "shake"); }});
  }

  Status turn_to(Hand& h, const cv::Vec3d& at, const cv::Matx33d& start, double turned) {
    const cv::Vec3d rpy = sim::rpy_of(yaw_matrix(turned) * start);
    return h.arm.move(v3(at), {rpy[0], rpy[1], rpy[2]}, o_.speed, "turn");
  }

  // Whether the gripper says it holds something, given the world a moment to pass the closing
  // on (its truth comes at 10 Hz).
  bool felt_holding(const Hand& h) {
    for (int i = 0; i < 20; ++i) {
      if (h.holding()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return h.holding();
  }

  // ---- scoring, by the world's truth ---------------------------------------------------------

  void score_detection(const Aim& aim) {
    auto truth = world_.request(0, 0);
    if (!truth) return;
    for (const auto& towel : truth->towels)
      for (int k = 0; k < 4; ++k)
        if (towel.held_by[k] < 0 && cv::norm(world::corner_position(towel, k) - aim.position) < 0.10) {
          ++result_.correct_detections;
          return;
        }
  }

  // The corner of `towel` gripper `g` holds, or -1: cloth it holds lies within 5 cm of the
  // corner on the flat towel. (The world's own held_by wants the corner's node itself between
  // the pads; source 000 grasps 5 cm in from the tip, as grasp.corner does, and a pinch there
  // that reaches towards the corner holds it.)
  static int corner_held(const graspflow_msgs::world_truth_t& truth, int towel_index, int g) {
    const auto& towel = truth.towels.at(static_cast<size_t>(towel_index));
    const auto& gripper = truth.grippers.at(static_cast<size_t>(g));
    int best = -1;
    double nearest = kCornerHeldM;
    for (int k = 0; k < 4; ++k) {
      // corner k in towel coordinates: (0, 0), (w, 0), (w, l), (0, l) (towel_truth_t)
      const cv::Vec2d corner(k == 1 || k == 2 ? towel.width_m : 0.0, k >= 2 ? towel.length_m : 0.0);
      for (int i = 0; i < gripper.num_held; ++i)
        if (gripper.held_towel[static_cast<size_t>(i)] == towel_index)
          if (const double d = cv::norm(world::node_uv(towel, gripper.held_node[static_cast<size_t>(i)]) - corner); d <= nearest)
            nearest = d, best = k;
    }
    return best;
  }
  static constexpr double kCornerHeldM = 0.05;

  void score_grasp(const Hand& grasper) {
    auto truth = world_.request(0, 0);
    if (!truth) return;
    for (int t = 0; t < truth->num_towels; ++t)
      if (corner_held(*truth, t, grasper.index) >= 0) {
        ++result_.correct_grasps;
        return;
      }
  }

  // The check's verdict against the world's truth, for the report: a poor fit is right when
  // the grips do not hold two adjacent corners of one towel; a good fit when they do and the
  // side held is told right (of a towel within 3 cm of square, either side is short).
  void score_check(bool poor, bool short_side, const HangingRectangle& fit) {
    UntwistVerdict v;
    v.poor_fit = poor;
    v.short_side = short_side;
    v.fit = fit.str();
    v.width_m = fit.width_m;
    v.height_m = fit.height_m;
    auto truth = world_.request(0, 0);
    if (truth)
      for (int t = 0; t < truth->num_towels; ++t) {
        const int a = corner_held(*truth, t, 0), b = corner_held(*truth, t, 1);
        if (a < 0 || b < 0 || a == b || !((a + 1) % 4 == b || (b + 1) % 4 == a)) continue;
        const auto& towel = truth->towels[static_cast<size_t>(t)];
        const bool width_side = std::min(a, b) == 0 ? std::max(a, b) == 1 : std::min(a, b) == 2;  // {0,1} or {2,3}
        const double held = width_side ? towel.width_m : towel.length_m, other = width_side ? towel.length_m : towel.width_m;
        v.adjacent = true;
        v.held_side_m = held;
        v.other_side_m = other;
        v.side_right = std::abs(held - other) <= 0.03 || (held < other) == short_side;
      }
    result_.untwists.push_back(v);
  }

  // Where a fold left the towel's corners, by the truth: after a good first fold each corner has
  // another within a centimetre or two (the held ones on the far ones), after a good second fold
  // all four are together.
  void score_fold(State s) {
    auto truth = world_.request(0.1, 2);
    if (!truth || truth->num_towels == 0) return;
    std::array<cv::Vec2d, 4> c;
    cv::Vec2d middle(0, 0);
    for (int k = 0; k < 4; ++k) {
      const cv::Vec3d p = world::corner_position(truth->towels[0], k);
      c[static_cast<size_t>(k)] = {p[0], p[1]};
      middle += c[static_cast<size_t>(k)] / 4;
    }
    FoldCorners f;
    f.step = std::string(name(s));
    for (size_t i = 0; i < 4; ++i) {
      double nearest = 1e9;
      for (size_t j = 0; j < 4; ++j)
        if (j != i) nearest = std::min(nearest, cv::norm(c[i] - c[j]));
      f.paired_m = std::max(f.paired_m, nearest);
      f.gathered_m = std::max(f.gathered_m, cv::norm(c[i] - middle));
    }
    result_.folds.push_back(f);
  }

  void judge() {
    auto truth = world_.request(0.1, 2);
    if (!truth) {
      result_.verdict = "no truth from the world: " + truth.message();
      return;
    }
    // The fold, by the world's truth (fold/judge.h): the first towel folded in quarters on the
    // stack, else what is wrong with the first towel.
    for (int t = 0; t < truth->num_towels; ++t) {
      const auto& towel = truth->towels[static_cast<size_t>(t)];
      std::vector<cv::Vec3d> nodes;
      for (const auto& n : towel.nodes) nodes.emplace_back(n[0], n[1], n[2]);
      const std::array<int, 4> corners = {0, towel.nx - 1, towel.nx * towel.ny - 1, towel.nx * (towel.ny - 1)};
      FoldVerdict v = judge_quarter_fold(nodes, corners, towel.width_m, towel.length_m, StackArea{});
      if (t == 0 || v.folded) result_.fold = v;
      if (v.folded) break;
    }
    for (int t = 0; t < truth->num_towels; ++t) {
      const int by[2] = {corner_held(*truth, t, 0), corner_held(*truth, t, 1)};
      result_.corners_held += (by[0] >= 0) + (by[1] >= 0 && by[1] != by[0]);
      if (by[0] >= 0 && by[1] >= 0 && by[0] != by[1]) {
        const bool adjacent = (by[0] + 1) % 4 == by[1] || (by[1] + 1) % 4 == by[0];
        result_.two_corners = adjacent;
        result_.verdict = "the left gripper holds corner " + std::to_string(by[0]) + ", the right corner " +
                          std::to_string(by[1]) + (adjacent ? ": adjacent corners" : ": opposite corners");
        return;
      }
      for (int g = 0; g < 2; ++g)
        if (by[g] >= 0) result_.verdict = "the " + truth->grippers[static_cast<size_t>(g)].name + " gripper holds corner " + std::to_string(by[g]) + "; ";
    }
    std::string held;
    for (const auto& g : truth->grippers) held += " " + g.name + " holds " + std::to_string(g.num_held) + " nodes;";
    result_.verdict += std::to_string(result_.corners_held) + " corners held; no towel by a corner in each gripper:" + held;
  }

  const TrialOptions& o_;
  std::shared_ptr<bus::LcmBus> lcm_;
  world::LiveGraph graph_;
  TrialResult& result_;
  Layout layout_;
  drivers::PlannerPresence planner_;
  std::array<Hand, 2> hands_;
  world::WorldClient world_;
  Procedure procedure_;
  int holder_;  ///< the hand holding the towel (the first corner's, once there are two)
  int pickups_ = 0;
  bool give_up_ = false;  ///< the step's outcome is taken, then the trial ends
  bool faulted_ = false;  ///< the cell failed mid-step: the trial ends without an outcome
  double lowest_corner_z_ = 1e9;
  std::array<double, 2> yaw_{0, 0};  ///< the wrists' turns, fingers down (left, right)
  int table_pictures_ = 0;
  int folds_ = 0, fold_pictures_ = 0;  ///< for --pictures' fold-F-K.png
  std::optional<OnTable> regrasped_on_;  ///< the towel on the table as the last grasp there saw it
  double towel_length_ = 0.5;  ///< the side hanging down from the held one, as the untwist's fit says

  std::mutex mutex_;
  std::condition_variable changed_;
  std::map<int64_t, graspflow_msgs::grasp_plan_t> plans_;  ///< by the world's frame number
  std::optional<graspflow_msgs::image_t> colour_, depth_;
  std::optional<graspflow_msgs::image_t> picture_;  ///< the image picture() waits for
  std::vector<View> views_;           ///< the main thread's alone
  Clock::time_point looked_at_{};     ///< when the last picture was taken
  std::map<int64_t, graspflow_msgs::corners3d_t> corners_;  ///< the graph's 3-D corners, by frame
  bus::LcmBus::Subscription plan_sub_, corners_sub_;
  std::vector<bus::LcmBus::Subscription> rgbd_subs_;
};

}  // namespace

int run_trial(const TrialOptions& o, TrialResult& result) {
  if (!o.pictures.empty()) {
    std::error_code error;
    std::filesystem::create_directories(o.pictures, error);
    if (error) {
      log_note("--pictures " + o.pictures + ": " + error.message());
      return 2;
    }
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
  if (Status s = trial.start_graph(); !s.is_ok()) {
    log_note(s.message());
    return 2;
  }
  return trial.run();
}

std::string to_text(const TrialResult& r) {
  std::ostringstream out;
  char line[200];
  out << "trial: " << (r.reached ? "reached where it was to go" : "did not reach where it was to go") << "\n";
  out << "  by the world's truth: " << r.verdict << "\n";
  for (const FoldCorners& f : r.folds) {
    std::snprintf(line, sizeof line, "  after %s, by the truth: every corner within %.1f cm of another, within %.1f cm of their middle\n",
                  f.step.c_str(), 100 * f.paired_m, 100 * f.gathered_m);
    out << line;
  }
  out << "  the fold, by the world's truth: " << (r.fold.folded ? "folded in quarters on the stack" : r.fold.why);
  std::snprintf(line, sizeof line, " (footprint %.2f x %.2f m; corners %.1f, %.1f, %.1f, %.1f cm from where the fold puts them)\n",
                r.fold.side_a_m, r.fold.side_b_m, 100 * r.fold.corner_error_m[0], 100 * r.fold.corner_error_m[1],
                100 * r.fold.corner_error_m[2], 100 * r.fold.corner_error_m[3]);
  out << line;
  out << "  ended: " << r.stopped << "\n";
  std::snprintf(line, sizeof line, "  corner attempts %d, correct detections %d, correct grasps %d, misses found %d\n",
                r.attempts, r.correct_detections, r.correct_grasps, r.misses);
  out << line;
  for (const auto& [corner, frames] : r.frames_per_corner) out << "  frames processed, " << corner << ": " << frames << "\n";
  int right = 0;
  for (const UntwistVerdict& v : r.untwists) right += v.right();
  std::snprintf(line, sizeof line, "  untwists %zu, checked right by the truth %d, pulls taut and looks %d\n", r.untwists.size(),
                right, r.untwist_checks);
  out << line;
  for (const UntwistVerdict& v : r.untwists) {
    out << "    untwist: " << (v.poor_fit ? "a mis-grasp" : v.short_side ? "a short side held" : "a long side held") << "; "
        << v.fit << "; by the truth: ";
    if (!v.adjacent) out << "not two adjacent corners";
    else {
      std::snprintf(line, sizeof line, "a %.2f m side held, the other %.2f m", v.held_side_m, v.other_side_m);
      out << line;
    }
    out << (v.right() ? " (right)" : " (wrong)") << "\n";
  }
  out << "  step            occurrences   wall_s   simulated_s\n";
  for (const auto& [step, d] : r.steps) {
    std::snprintf(line, sizeof line, "  %-15s %11d %8.1f %13.1f\n", step.c_str(), d.occurrences, d.wall_s, d.simulated_s);
    out << line;
  }
  std::snprintf(line, sizeof line, "  total           %11s %8.1f %13.1f\n", "", r.wall_s, r.simulated_s);
  out << line << "  transitions:\n";
  for (const Step& s : r.log)
    out << "    " << s.index << ". " << name(s.from) << " -> " << name(s.to) << " on " << name(s.event)
        << (s.recovery ? " (recovery)" : "") << ": " << s.reason << "\n";
  return out.str();
}

}  // namespace graspflow::fold
