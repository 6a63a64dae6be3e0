#include "fold/cell_trial.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <functional>
#include <cstdio>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include "bus/bus.h"
#include "bus/lcm_section.h"
#include "bus/stats_publisher.h"
#include "drivers/client/robot_client.h"
#include "engine/log.h"
#include "engine/registry.h"
#include "engine/scheduler.h"
#include "fold/messages.h"
#include "graspflow_msgs/corners3d_t.hpp"
#include "graspflow_msgs/grasp_plan_t.hpp"
#include "graspflow_msgs/image_t.hpp"
#include "sim/frames.h"
#include "stages/act/grasp.h"
#include "stages/lcm_codec.h"
#include "world/cell.h"
#include "world/client.h"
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
        graph_(std::move(graph)),
        lcm_(std::move(lcm)),
        result_(result),
        planner_(lcm_, key, kSender),
        hands_{Hand{"left", 0, {lcm_, o.left_arm, key, kSender}, {lcm_, o.left_gripper, key, kSender},
                    world::CellSpec::standard().grippers[0].start.position},
               Hand{"right", 1, {lcm_, o.right_arm, key, kSender}, {lcm_, o.right_gripper, key, kSender},
                    world::CellSpec::standard().grippers[1].start.position}},
        world_(lcm_, o.world) {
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

  /// Runs the perception graph on its own thread until stop_graph(), its statistics on the
  /// graph's stats channel as `graspflow run` has them.
  Status start_graph() {
    RunOptions options;
    options.on_failure = [](const std::string& message) { log_note(message); };
    options.on_opened = [this] {
      std::lock_guard lock(mutex_);
      graph_opened_ = true;
      changed_.notify_all();
    };
    options.on_frame_done = [this](const FrameDone& d) {  // by the world's frame number
      std::lock_guard lock(mutex_);
      done_frames_.insert(static_cast<int64_t>(d.source_seq));
      changed_.notify_all();
    };
    scheduler_ = std::make_unique<Scheduler>(graph_, options);
    const bus::LcmSection section = bus::LcmSection::of(graph_);
    if (!section.stats_channel.empty())
      stats_.emplace(*scheduler_, graph_, lcm_, section.stats_channel, section.stats_hz);
    graph_thread_ = std::thread([this] {
      RunResult r = scheduler_->run();
      std::lock_guard lock(mutex_);
      graph_result_ = std::move(r);
      changed_.notify_all();
    });
    std::unique_lock lock(mutex_);
    changed_.wait_for(lock, std::chrono::seconds(120), [&] { return graph_opened_ || graph_result_.has_value(); });
    if (graph_result_) return Status::error(o_.graph + ": " + graph_result_->status.message());
    if (!graph_opened_) return Status::error(o_.graph + ": its stages did not open within 120 s");
    return Status::ok();
  }

  void stop_graph() {
    if (!scheduler_) return;
    scheduler_->request_stop();
    if (graph_thread_.joinable()) graph_thread_.join();
    stats_.reset();
  }
  ~Trial() { stop_graph(); }

  int run() {
    const auto wall0 = Clock::now();
    const double sim0 = simulated_now();
    while (static_cast<int>(procedure_.log().size()) < o_.max_transitions) {
      const State s = procedure_.state();
      if (interrupted()) {
        result_.stopped = "interrupted in " + std::string(name(s));
        break;
      }
      if (s == o_.until) {
        result_.stopped = "reached " + std::string(name(s)) +
                          (s == State::Untwist ? ": untwisting and folding are not built yet" : "");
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
    const bool truth_agrees = o_.until == State::SecondCorner ? result_.corners_held >= 1 : result_.two_corners;
    result_.reached = procedure_.state() == o_.until && truth_agrees;
    return result_.reached ? 0 : 1;
  }

 private:
  bool interrupted() const { return o_.interrupted && o_.interrupted->load(); }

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
    if (depth_msg.encoding != "mono16" || depth_msg.size != depth_msg.width * depth_msg.height * 2 ||
        depth_msg.width != colour->bgr.cols || depth_msg.height != colour->bgr.rows)
      return Status::error("the RGB-D depth image of frame " + std::to_string(truth->frame) + " is not mono16 of the colour's size");
    const cv::Mat depth(depth_msg.height, depth_msg.width, CV_16U, depth_msg.data.data());

    const auto cam_it = std::find_if(layout_.cell.cameras.begin(), layout_.cell.cameras.end(),
                                     [](const world::CameraSpec& c) { return c.name == "rgbd"; });
    if (cam_it == layout_.cell.cameras.end()) return Status::error("the cell has no rgbd camera");
    const world::CameraSpec& cam = *cam_it;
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

  std::pair<Event, std::string> pickup() {
    if (++pickups_ > o_.max_pickups) {
      give_up_ = true;
      return {Event::NothingLifted, "giving up: " + std::to_string(o_.max_pickups) + " pickups did not get to " +
                                        std::string(name(o_.until))};
    }
    Hand& hand = hands_[1];  // the right arm reaches the pile table (y < 0)
    if (Status s = in_order({[&] { return hands_[0].jaws.open(0.085); }, [&] { return hand.jaws.open(0.085); },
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
    if (Status s = in_order({[&] { return hand.arm.move(v3(c + cv::Vec3d(0, 0, 0.15)), down, o_.speed, "approach"); },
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
    if (Status s = in_order({[&] { return grasper.jaws.open(0.085); }, [&] { return park(grasper); },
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
      wait_for_view(static_cast<int64_t>(views_.size()) - graph_.pipeline.depth);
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
    if (Status s = in_order({[&] { return grasper.jaws.open(0.085); },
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
      if (Status s = in_order({[&] { return holder.jaws.open(0.085); }, [&] { return park(holder); },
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
    for (size_t v = static_cast<size_t>(first_view); v < views_.size(); ++v) n += done_frames_.count(views_[v].frame) > 0;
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
      if (!done_frames_.count(views_[v].frame)) ++unseen;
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

  // Until the graph is done with view `v` (at most 30 s), as the engine tells
  // (RunOptions::on_frame_done), and its plan, if it made one, has had its moment on the bus;
  // or until its pair is known lost: the graph has finished every frame it got, and it got a
  // later one (the capture makes frames in the world's order) or has been idle for a second
  // since the picture. Views before the first are done.
  void wait_for_view(int64_t v) {
    if (v < 0) return;
    const int64_t frame = views_.at(static_cast<size_t>(v)).frame;
    const auto give_up = Clock::now() + std::chrono::seconds(30);
    std::optional<Clock::time_point> idle_since;
    while (Clock::now() < give_up) {
      bool later_done = false;
      {
        std::unique_lock lock(mutex_);
        if (done_frames_.count(frame)) {
          lock.unlock();
          std::this_thread::sleep_for(std::chrono::milliseconds(100));  // its plan, sent before, arrives
          return;
        }
        later_done = !done_frames_.empty() && *done_frames_.rbegin() > frame;
      }
      const Progress p = scheduler_->progress();
      const bool idle = p.admitted == p.completed + p.dropped + p.failed;
      if (!idle) idle_since.reset();
      else if (!idle_since) idle_since = Clock::now();
      if (idle && (later_done || Clock::now() - std::max(*idle_since, looked_at_) > std::chrono::seconds(1))) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }

  // ---- recovery ----------------------------------------------------------------------------

  std::pair<Event, std::string> drop_to_pile() {
    const world::TableSpec& pile = layout_.cell.pile;
    const cv::Vec3d over(pile.centre[0], pile.centre[1], pile.centre[2] + 0.5);
    for (Hand& h : hands_)
      if (h.holding())
        if (Status s = in_order({[&] { return h.arm.move(v3(over), {kPi, 0, 0}, o_.speed, "over the pile"); },
                                 [&] { return h.jaws.open(0.085); }});
            !s.is_ok())
          return fault(s);
    for (Hand& h : hands_)
      if (Status s = in_order({[&] { return h.jaws.open(0.085); }, [&] { return park(h); }}); !s.is_ok()) return fault(s);
    if (auto settled = world_.request(0.1, 4); !settled) return fault(settled.status());
    return {Event::Dropped, "the towel let fall over the pile"};
  }

  // ---- motions -------------------------------------------------------------------------------

  // Runs the motions in order; the first that fails ends them, with its reason.
  static Status in_order(std::initializer_list<std::function<Status()>> motions) {
    for (const auto& motion : motions)
      if (Status s = motion(); !s.is_ok()) return s;
    return Status::ok();
  }

  // A motion the cell refused, or a world that stopped answering: the trial cannot go on.
  std::pair<Event, std::string> fault(const Status& s) {
    faulted_ = true;
    result_.stopped = "the cell failed: " + s.message();
    return {Event::Dropped, s.message()};
  }

  // A failed grasp: the jaws open and the arm backs off to its place.
  std::pair<Event, std::string> retreat(Hand& h, std::pair<Event, std::string> outcome) {
    if (Status s = in_order({[&] { return h.jaws.open(0.085); }, [&] { return park(h); }}); !s.is_ok()) return fault(s);
    return outcome;
  }

  Status park(Hand& h) {
    if (cv::norm(h.at() - h.start) < 0.01) return Status::ok();
    // Up first, then over: a hand under the hanging towel does not drag through it.
    const cv::Vec3d at = h.at();
    const cv::Vec3d rpy = sim::rpy_of(h.rotation());
    return in_order({[&] { return h.arm.move(v3({at[0] - 0.15, at[1], at[2]}), {rpy[0], rpy[1], rpy[2]}, o_.speed, "back off"); },
                     [&] { return h.arm.move(v3(h.start), {kPi, 0, 0}, o_.speed, "park"); }});
  }

  // Source 000 shakes the towel before each attempt, so that it hangs freely.
  Status shake(Hand& h) {
    const cv::Vec3d at = h.at();
    const cv::Vec3d rpy = sim::rpy_of(h.rotation());
    const drivers::Vec3d r{rpy[0], rpy[1], rpy[2]};
    return in_order({[&] { return h.arm.move(v3(at + cv::Vec3d(0, 0, 0.06)), r, 0.5, "shake"); },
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

  void judge() {
    auto truth = world_.request(0.1, 2);
    if (!truth) {
      result_.verdict = "no truth from the world: " + truth.message();
      return;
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
  Graph graph_;
  std::shared_ptr<bus::LcmBus> lcm_;
  TrialResult& result_;
  Layout layout_;
  drivers::PlannerPresence planner_;
  std::array<Hand, 2> hands_;
  world::WorldClient world_;
  Procedure procedure_;
  int holder_ = 1;  ///< the hand holding the towel
  int pickups_ = 0;
  bool give_up_ = false;  ///< the step's outcome is taken, then the trial ends
  bool faulted_ = false;  ///< the cell failed mid-step: the trial ends without an outcome
  double lowest_corner_z_ = 1e9;

  std::mutex mutex_;
  std::condition_variable changed_;
  std::map<int64_t, graspflow_msgs::grasp_plan_t> plans_;  ///< by the world's frame number
  std::optional<graspflow_msgs::image_t> colour_, depth_;
  std::set<int64_t> done_frames_;     ///< the world's frames the graph is done with
  std::vector<View> views_;           ///< the main thread's alone
  Clock::time_point looked_at_{};     ///< when the last picture was taken
  std::map<int64_t, graspflow_msgs::corners3d_t> corners_;  ///< the graph's 3-D corners, by frame
  bus::LcmBus::Subscription plan_sub_, corners_sub_;
  std::vector<bus::LcmBus::Subscription> rgbd_subs_;

  std::unique_ptr<Scheduler> scheduler_;
  std::optional<bus::StatsPublisher> stats_;
  std::thread graph_thread_;
  bool graph_opened_ = false;
  std::optional<RunResult> graph_result_;
};

}  // namespace

int run_trial(const TrialOptions& o, TrialResult& result) {
  auto key = bus::CommandKey::load(o.key_file);
  if (!key) {
    log_note(key.message());
    return 2;
  }
  Diagnostics diags;
  auto graph = load_graph(o.graph, o.graph_overrides, StageRegistry::global(), diags);
  if (!graph) {
    std::fprintf(stderr, "%s%s: not loaded\n", diags.str().c_str(), o.graph.c_str());
    return 2;
  }
  // The graph's LCM, for the procedure too: one --lcm-url moves both.
  auto lcm = bus::LcmBus::open(bus::LcmSection::of(*graph).url);
  if (!lcm) {
    log_note(lcm.message());
    return 2;
  }
  Trial trial(o, std::move(*graph), *lcm, *key, result);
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
  out << "  ended: " << r.stopped << "\n";
  std::snprintf(line, sizeof line, "  corner attempts %d, correct detections %d, correct grasps %d, misses found %d\n",
                r.attempts, r.correct_detections, r.correct_grasps, r.misses);
  out << line;
  for (const auto& [corner, frames] : r.frames_per_corner) out << "  frames processed, " << corner << ": " << frames << "\n";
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
