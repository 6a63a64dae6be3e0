// graspflow hanging eval: source 003's outline-point grasping (section 4.3.4's procedure, 4.3.5's
// figures) on towels simulated hanging from one gripper, each judged by the simulated cloth.
#include "cli/hanging.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cli/commands.h"
#include "cli/progress.h"
#include "cli/threads.h"
#include "engine/log.h"
#include "eval/hanging.h"
#include "sim/catalogue.h"
#include "sim/depth_sensor.h"
#include "sim/scene.h"
#include "stages/debug_images.h"
#include "stages/grasp/outline.h"
#include "stages/grasp/outline_selection.h"
#include "stages/opencv_threads.h"
#include "stages/segment/depth_cone.h"

namespace graspflow::cli {

namespace fs = std::filesystem;

namespace {

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// One view of the turning towel: what the procedure sees of it, and the truth it is judged by.
struct SeenView {
  int index = 0;
  double rotation_deg = 0;
  vision::DepthImage depth;
  cv::Mat mask;
  vision::OutlineView outline;
  cv::Mat hem_m, true_depth;  // truth
  sim::ClothMesh mesh;        // truth
};

/// One graspability check of a candidate, and the truth about it.
struct Check {
  int view = 0;
  vision::OutlineCandidate candidate;
  vision::GraspCandidate grasp;
  double seconds = 0;   // the check, the cloud's index included, on one core
  bool on_outline = false;
  int layers = -1;      // of a feasible grasp: the pieces of cloth between the fingers
};

struct Trial {
  int views_seen = 0;
  double turned_s = 0;      // the robot's turning until the decision
  bool early = false;       // a fold decided before a full turn
  int fold_views = 0;       // the chosen fold's sightings
  std::vector<int> sightings;  // of every fold tracked, most first
  int fold_views_detected = 0;  // views with at least one fold
  double detect_s = 0;      // the cone, edges and folds of every view until the decision
  std::vector<Check> checks;
  int suggested = -1;       // the check that is the grasp point
  double grip_u = 0, grip_v = 0, towel_w = 0, towel_l = 0;
};

/// A towel held at a random point and turned in view, simulated one view at a time as the
/// procedure asks for them.
class TurningTowel {
 public:
  TurningTowel(const HangingEvalCommand& command, uint64_t seed) : views_(command.views), crease_m_(command.crease_m) {
    sim::SceneSpec spec;
    spec.towel = sim::random_towel(seed);
    spec.grip = sim::random_grip(sim::GripKind::Point, spec.towel, seed);
    spec.grip.position = cv::Vec3d(0, -0.42, 1.1);  // capture.synthetic_towel's
    spec.rig.size = cv::Size(command.width, command.height);
    spec.rig.focal_px = 1400.0 * command.width / 1632;
    // The robot turns the garment steadily and takes its depth images as it turns (source 003:
    // "rotated up to 360 degrees while several depth images are acquired"), a full turn in
    // turn_s: the cloth does not settle between views.
    spec.sim.turn_s = command.turn_s / command.views;
    spec.sim.settle_s = 0;
    spec.truth_maps = true;
    spec.seed = seed;
    scene_ = std::make_unique<sim::Scene>(spec);
    scene_->settle();
    seed_ = seed;
    // The cone's defaults, which open() accepts (its only failures are bad parameters).
    (void)cone_.open(Params::defaults(cone_contract_.params));
  }
  const sim::SceneSpec& spec() const { return scene_->spec(); }
  int views() const { return views_; }

  /// View k, turning the towel on to it if not yet seen; `perceive_s`: the time its perception
  /// took (0 when it had been seen).
  const SeenView& view(int k, double& perceive_s) {
    perceive_s = 0;
    while (static_cast<int>(seen_.size()) <= k) {
      const int index = static_cast<int>(seen_.size());
      if (index > 0) scene_->turn(360.0 / views_);
      const sim::Pose pose = scene_->pose();
      sim::View rendered = scene_->render_view(pose, index);
      SeenView v;
      v.index = index;
      v.rotation_deg = pose.rotation_deg;
      v.depth.metres = sim::DepthSensorModel{}.measure(rendered.truth.depth, seed_ * 1000003 + static_cast<uint64_t>(index));
      const sim::Camera& camera = scene_->left_camera();
      v.depth.fx = v.depth.fy = camera.focal_px;
      v.depth.cx = camera.cx;
      v.depth.cy = camera.cy;
      vision::FrameInfo info;
      info.index = index;
      info.rotation_deg = pose.rotation_deg;
      info.has_rotation = true;
      for (const cv::Point2d& g : rendered.grips_left) info.grips.emplace_back(g);
      const auto now = Clock::now();
      const auto seq = static_cast<uint64_t>(index);
      FrameContext frame(cone_contract_, seq, now,
                                 {{Packet::make(v.depth, seq, now)}, {}, {Packet::make(info, seq, now)}},
                                 nullptr);
      if (cone_.process(frame).is_ok() && !frame.outputs()[0].empty()) {
        v.mask = frame.outputs()[0].get<vision::Foreground>().mask;
        // grasp.outline's defaults, its grip_clear_px (at 1632 px) scaled to the image.
        vision::OutlineGrasp::Settings settings;
        settings.grip_clear_px *= v.depth.metres.cols / 1632.0;
        settings.crease_m = crease_m_;
        v.outline = vision::find_outline(v.depth, v.mask, &info, settings);
        merged_.add_view(vision::masked_cloud(v.depth, v.mask), spec().grip.position, v.rotation_deg);
      }
      perceive_s = seconds_since(now);
      // What a check and its truth need, kept only for views with something to check (a
      // view's maps are some 7 MB at 816x612, and a turn is 90 views).
      if (!v.outline.candidates.empty()) {
        v.hem_m = rendered.truth.hem_m;
        v.true_depth = rendered.truth.depth;
        v.mesh = pose.mesh;
      } else {
        v.depth.metres.release();
        v.mask.release();
      }
      seen_.push_back(std::move(v));
    }
    return seen_[static_cast<size_t>(k)];
  }
  const SeenView& seen(int k) const { return seen_[static_cast<size_t>(k)]; }
  /// The cloth as a collision test sees it in view `v`: the views so far merged, or that view's alone.
  std::vector<cv::Vec3f> cloud_for(const SeenView& v, bool single_view) const {
    return single_view ? vision::masked_cloud(v.depth, v.mask) : merged_.in_view(spec().grip.position, v.rotation_deg);
  }
  int seen_count() const { return static_cast<int>(seen_.size()); }

 private:
  int views_;
  uint64_t seed_ = 1;
  std::unique_ptr<sim::Scene> scene_;
  vision::DepthConeSegment cone_;
  Contract cone_contract_ = vision::DepthConeSegment::contract();
  double crease_m_ = 0.008;
  vision::MergedCloud merged_;
  std::vector<SeenView> seen_;
};

Check check(const TurningTowel& towel, const SeenView& v, const vision::OutlineCandidate& c, bool single_view) {
  Check out;
  out.view = v.index;
  out.candidate = c;
  const auto t0 = Clock::now();
  const vision::Graspability graspability(towel.cloud_for(v, single_view));
  const vision::VirtualGripper gripper;
  out.grasp = vision::check_candidate(graspability, gripper, c, 18);
  out.seconds = seconds_since(t0);
  out.on_outline = eval::on_real_outline(c.pixel, v.hem_m, v.true_depth);
  if (out.grasp.feasible) {
    const cv::Vec3d across = out.grasp.approach.cross(out.grasp.closing);
    cv::Matx33d R;
    for (int k = 0; k < 3; ++k) {
      R(k, 0) = out.grasp.approach[k];
      R(k, 1) = out.grasp.closing[k];
      R(k, 2) = across[k];
    }
    out.layers = eval::layers_grasped(v.mesh, gripper, out.grasp.position, R);
  }
  return out;
}

/// The view a trial's grasp point was chosen in: its depth, mask, edges and folds (red), the
/// point (green on the real outline, magenta not) and the truth's verdict.
void draw(const HangingEvalCommand& command, int index, const SeenView& v, const Check& c) {
  cv::Mat shown = vision::DebugImages::depth_in_mask(v.depth.metres, v.mask);
  for (const auto& e : v.outline.edges.edges) cv::polylines(shown, e.fine, false, {0, 200, 255}, 1);
  for (const auto& verdict : v.outline.verdicts)
    if (verdict.is_fold()) cv::circle(shown, v.outline.edges.junctions[verdict.junction].at, 6, {0, 0, 255}, 2);
  const cv::Scalar colour = c.on_outline ? cv::Scalar(0, 255, 0) : cv::Scalar(255, 0, 255);
  cv::drawMarker(shown, c.candidate.pixel, colour, cv::MARKER_CROSS, 18, 2);
  char text[160];
  std::snprintf(text, sizeof text, "trial %d view %d: %s, %s, %s", index, v.index, c.candidate.what(),
                c.on_outline ? "on the outline" : "NOT on the outline",
                !c.grasp.feasible ? "not graspable" : c.layers == 1 ? "one layer" : (std::to_string(c.layers) + " layers").c_str());
  cv::putText(shown, text, {10, 24}, cv::FONT_HERSHEY_SIMPLEX, 0.6, {255, 255, 255}, 1, cv::LINE_AA);
  cv::imwrite((fs::path(command.pictures) / ("trial_" + std::to_string(index) + ".png")).string(), shown);
}

/// Section 4.3.4 on one towel: turn, vote on folds, stop early on a fold seen often enough; the
/// chosen fold checked for graspability; failing that, the horizontal edges seen, the most
/// level first, until one is graspable.
Trial run_trial(const HangingEvalCommand& command, int index) {
  TurningTowel towel(command, command.seed + static_cast<uint64_t>(index));
  Trial t;
  t.grip_u = towel.spec().grip.point_uv.x;
  t.grip_v = towel.spec().grip.point_uv.y;
  t.towel_w = towel.spec().towel.width_m;
  t.towel_l = towel.spec().towel.length_m;
  vision::FoldVoteSettings vote_settings;
  vote_settings.decide_after = command.decide_after;
  vote_settings.at_least = command.at_least;
  vote_settings.match_m = command.match_m;
  vision::FoldVotes votes(vote_settings);
  std::optional<vision::FoldVotes::Fold> fold;
  for (int k = 0; k < towel.views() && !fold; ++k) {
    double s = 0;
    const SeenView& v = towel.view(k, s);
    t.detect_s += s;
    votes.add_view(k, v.outline.candidates, towel.spec().grip.position, v.rotation_deg);
    fold = votes.decided();
    t.early = fold.has_value() && k + 1 < towel.views();
  }
  if (!fold) fold = votes.best();
  t.views_seen = towel.seen_count();
  t.turned_s = (t.views_seen - 1) * command.turn_s / command.views;
  for (const auto& f : votes.folds()) t.sightings.push_back(f.views);
  std::sort(t.sightings.rbegin(), t.sightings.rend());
  for (int k = 0; k < t.views_seen; ++k)
    for (const auto& c : towel.seen(k).outline.candidates) {
      if (c.fold) {
        ++t.fold_views_detected;
        break;
      }
    }
  auto try_check = [&](const SeenView& v, const vision::OutlineCandidate& c) {
    t.checks.push_back(check(towel, v, c, command.single_view));
    if (t.checks.back().grasp.feasible) t.suggested = static_cast<int>(t.checks.size()) - 1;
    return t.suggested >= 0;
  };
  auto done = [&] {
    if (!command.pictures.empty() && !t.checks.empty()) {
      const Check& shown = t.checks[static_cast<size_t>(t.suggested >= 0 ? t.suggested : 0)];
      draw(command, index, towel.seen(shown.view), shown);
    }
    return t;
  };
  if (fold) {
    t.fold_views = fold->views;
    if (try_check(towel.seen(fold->last_view), fold->last)) return done();
  }
  // The hemlines: those of the views seen so far, the longest first (as grasp.outline orders
  // them: a wrinkle's short fragment is as level as a hem, its length tells them apart), then
  // those of each view still to come in the turn, until one is graspable.
  std::vector<std::pair<int, const vision::OutlineCandidate*>> level;
  auto add_level = [&](const SeenView& v) {
    for (const auto& c : v.outline.candidates)
      if (!c.fold) level.emplace_back(v.index, &c);
  };
  const auto longest_first = [](const auto& a, const auto& b) { return a.second->length_px > b.second->length_px; };
  for (int k = 0; k < towel.seen_count(); ++k) add_level(towel.seen(k));
  std::stable_sort(level.begin(), level.end(), longest_first);
  for (int k = towel.seen_count() - 1; static_cast<int>(t.checks.size()) < command.max_checks;) {
    for (const auto& [view, c] : level) {
      if (static_cast<int>(t.checks.size()) >= command.max_checks) break;
      if (try_check(towel.seen(view), *c)) return done();
    }
    level.clear();
    if (++k >= towel.views()) break;
    double s = 0;
    add_level(towel.view(k, s));
    std::stable_sort(level.begin(), level.end(), longest_first);
  }
  return done();
}

double share(int part, int whole) { return whole > 0 ? static_cast<double>(part) / whole : 0.0; }

}  // namespace

int hanging_eval(const HangingEvalCommand& command) {
  if (command.trials < 1 || command.views < 1) {
    std::fprintf(stderr, "graspflow hanging eval: --trials and --views must be at least 1\n");
    return 2;
  }
  if (!command.pictures.empty()) fs::create_directories(command.pictures);
  vision::use_engine_threads_only();
  (void)cv::haveImageWriter(".png");  // the codecs' table filled before the threads write
  std::vector<Trial> trials(static_cast<size_t>(command.trials));
  CountProgress progress("hanging", static_cast<uint64_t>(command.trials), "trials");
  const Status run = for_each_index(command.trials, threads_or_cores(command.threads), [&](int i) {
    trials[static_cast<size_t>(i)] = run_trial(command, i);
    progress.step();
    return Status::ok();
  });
  if (!run.is_ok()) {
    std::fprintf(stderr, "graspflow hanging eval: %s\n", run.message().c_str());
    return 1;
  }

  int suggested = 0, suggested_right = 0, suggested_folds = 0, suggested_folds_right = 0;
  int folds_checked = 0, folds_graspable = 0, edges_checked = 0, edges_graspable = 0, edges_right = 0;
  int folds_right = 0, early = 0, fold_trials = 0, one_layer = 0, feasible = 0;
  double detect_s = 0, check_s = 0, turned_s = 0;
  int checks = 0, views_to_decide = 0;
  nlohmann::json json;
  for (size_t i = 0; i < trials.size(); ++i) {
    const Trial& t = trials[i];
    early += t.early;
    detect_s += t.detect_s;
    turned_s += t.turned_s;
    views_to_decide += t.views_seen;
    fold_trials += t.fold_views > 0;
    nlohmann::json record = {{"trial", i},           {"seed", command.seed + i}, {"towel_m", {t.towel_w, t.towel_l}},
                             {"grip_uv_m", {t.grip_u, t.grip_v}}, {"views_seen", t.views_seen},
                             {"early", t.early},      {"fold_views", t.fold_views}, {"detect_s", t.detect_s}, {"turned_s", t.turned_s},
                             {"views_with_a_fold", t.fold_views_detected}, {"fold_sightings", t.sightings}};
    for (size_t k = 0; k < t.checks.size(); ++k) {
      const Check& c = t.checks[k];
      ++checks;
      check_s += c.seconds;
      if (c.candidate.fold) {
        ++folds_checked;
        folds_graspable += c.grasp.feasible;
        folds_right += c.on_outline;
      } else {
        ++edges_checked;
        edges_graspable += c.grasp.feasible;
        edges_right += c.on_outline;
      }
      if (c.grasp.feasible) {
        ++feasible;
        one_layer += c.layers == 1;
      }
      if (static_cast<int>(k) == t.suggested) {
        ++suggested;
        suggested_right += c.on_outline;
        suggested_folds += c.candidate.fold;
        suggested_folds_right += c.candidate.fold && c.on_outline;
      }
      record["checks"].push_back({{"view", c.view}, {"what", c.candidate.what()},
                                  {"pixel", {c.candidate.pixel.x, c.candidate.pixel.y}},
                                  {"graspable", c.grasp.feasible}, {"rejected_because", c.grasp.rejected_because},
                                  {"rounding_m", c.candidate.fold ? 0.0 : c.candidate.rounding_m},
                                  {"on_outline", c.on_outline}, {"layers", c.layers}, {"seconds", c.seconds},
                                  {"suggested", static_cast<int>(k) == t.suggested}});
    }
    json["trials"].push_back(record);
  }
  const int n = command.trials;
  std::printf("\nSource 003, section 4.3.5, on %d towels simulated hanging from a point (%d views a turn, %dx%d depth):\n",
              n, command.views, command.width, command.height);
  std::printf("%-52s %10s %8s\n", "", "here", "source");
  auto row = [](const char* what, const std::string& here, const char* paper) {
    std::printf("%-52s %10s %8s\n", what, here.c_str(), paper);
  };
  auto pct = [](int part, int whole) {
    char b[64];
    std::snprintf(b, sizeof b, "%.0f%% (%d/%d)", 100 * share(part, whole), part, whole);
    return std::string(b);
  };
  auto secs = [](double s) {
    char b[32];
    std::snprintf(b, sizeof b, "%.2f s", s);
    return std::string(b);
  };
  row("suggested grasp points on the real outline", pct(suggested_right, suggested), "97%");
  row("  of them folds, on the outline", pct(suggested_folds_right, suggested_folds), "98%");
  row("folds checked, on the outline", pct(folds_right, folds_checked), "98%");
  row("edges checked, on the outline (hems)", pct(edges_right, edges_checked), "93.6%");
  row("folds graspable", pct(folds_graspable, folds_checked), "76%");
  row("edges graspable", pct(edges_graspable, edges_checked), "72%");
  row("folds found before a full turn", pct(early, n), "77%");
  row("trials with a grasp point", pct(suggested, n), "");
  row("graspable grasps closing on one layer (mesh)", pct(one_layer, feasible), "");
  row("fold detection: turning until the decision (mean)", secs(turned_s / n), "13.2 s");
  char views_text[32];
  std::snprintf(views_text, sizeof views_text, "%.1f", static_cast<double>(views_to_decide) / n);
  row("  views until the decision (mean)", views_text, "");
  const double per_view_s = views_to_decide ? detect_s / views_to_decide : 0;
  std::snprintf(views_text, sizeof views_text, "%.0f ms", 1000 * per_view_s);
  row("  computation per view, one core (mean)", views_text, "");
  row("graspability check per candidate, one core (mean)", secs(checks ? check_s / checks : 0), "5.6 s");
  std::printf("(a full turn takes %.1f s, %.0f ms a view: the computation %s the turning)\n", command.turn_s,
              1000 * command.turn_s / command.views,
              per_view_s <= command.turn_s / command.views ? "keeps up with" : "does NOT keep up with");
  json["summary"] = {{"trials", n},
                     {"views_per_turn", command.views},
                     {"suggested", suggested},
                     {"suggested_on_outline", suggested_right},
                     {"folds_checked", folds_checked},
                     {"folds_on_outline", folds_right},
                     {"folds_graspable", folds_graspable},
                     {"edges_checked", edges_checked},
                     {"edges_on_outline", edges_right},
                     {"edges_graspable", edges_graspable},
                     {"early", early},
                     {"fold_trials", fold_trials},
                     {"feasible", feasible},
                     {"one_layer", one_layer},
                     {"turn_s", command.turn_s},
                     {"turned_s_mean", turned_s / n},
                     {"views_until_decision_mean", static_cast<double>(views_to_decide) / n},
                     {"detect_s_per_view", per_view_s},
                     {"check_s_mean", checks ? check_s / checks : 0.0}};
  if (!command.json.empty()) {
    std::ofstream f(command.json);
    f << json.dump(2) << "\n";
    if (!f) {
      std::fprintf(stderr, "graspflow hanging eval: cannot write %s\n", command.json.c_str());
      return 1;
    }
  }
  if (suggested == 0) {
    std::fprintf(stderr, "graspflow hanging eval: no trial found a graspable outline point\n");
    return 1;
  }
  return 0;
}

int hanging_trial(unfold::LowestPointOptions options, const std::string& report) {
  unfold::LowestPointResult result;
  return cell_trial_command(
      [&](const std::atomic<bool>& interrupted) {
        options.interrupted = &interrupted;
        return unfold::run_lowest_point_trial(options, result);
      },
      [&] { return unfold::to_text(result); }, report);
}

}  // namespace graspflow::cli
