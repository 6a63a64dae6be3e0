// One folding trial in the simulated cell (docs/folding.md): the steps of source 000 section IV
// driven through the real arm and gripper drivers (signed commands over LCM), with perception
// as graspflow graphs on the world's images, each step's outcome fed to the declared state
// machine (fold/procedure.h), whose every transition goes out on GRASPFLOW_PROCEDURE.
//
// Built so far: the pickup, the first and the second corner (with their retries, shakes, the
// miss found by pulling taut, the drop back to the pile). The untwist and the table folds are
// not: a trial ends at the two-corner grasp, and what it ends holding is judged by the world's
// truth (`TrialResult::two_corners`), never by what the procedure believes.
//
// What the procedure knows, as a real robot would: where its tools are (the drivers' status),
// whether a gripper holds something (its status, which in the cell the world's physics gives),
// the cell's fixed geometry (tables, cameras: world::CellSpec::standard()), and what the graphs
// see. The world's truth is read only to score the trial (detections, grasps, the end state).
#pragma once

#include <atomic>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "engine/graph_file.h"
#include "fold/judge.h"
#include "fold/procedure.h"

namespace graspflow::fold {

struct TrialOptions {
  std::string key_file;
  std::string graph = "graphs/fold_corners.yaml";  ///< the corner detector on the world's stereo pairs
  Overrides graph_overrides;                       ///< its lcm.url is the procedure's too
  std::string world = "WORLD";
  std::string left_arm = "GRASPFLOW_LEFT_ARM", right_arm = "GRASPFLOW_RIGHT_ARM";
  std::string left_gripper = "GRASPFLOW_LEFT_GRIPPER", right_gripper = "GRASPFLOW_RIGHT_GRIPPER";
  std::string procedure_channel = "GRASPFLOW_PROCEDURE";
  std::string plan_channel = "GRASPFLOW_GRASP_PLAN";  ///< where the graph's publish_plan sends
  std::string corners_channel = "GRASPFLOW_CORNERS3D";  ///< its corners in 3-D, for the log
  int64_t trial = 1;
  int views = 16;          ///< views an attempt, source 000 section IV
  double turn_deg = 12;    ///< between views
  double speed = 0.3;      ///< arm speed between places, m/s
  /// Pickups a trial gets (the first and each after a drop to the pile) before it gives up:
  /// source 000 starts again without end; a measured trial needs a bound.
  int max_pickups = 3;
  /// The trial ends when the procedure enters this state: second_corner (the first corner is
  /// held), untwist (two corners are held), spread (the untwist's check said which side is
  /// held: also spread_long, for a long side) or done (folded and stacked, the pile empty).
  State until = State::Done;
  int max_transitions = 60;
  /// Where the procedure begins: pickup, or untwist on a cell whose towel is already held by two
  /// adjacent corners (graspflow-world --scene two_corners; the left gripper counts as holding
  /// the first corner).
  State from = State::Pickup;
  /// When set, each untwist check's picture goes to DIR/untwist-N.jpg, with the foreground, the
  /// grips and the fitted rectangle drawn on it; each top-camera picture to table-N.jpg; and
  /// each fold's cloth by the world's truth, at each point of its arc, to fold-F-K.png.
  std::string pictures;
  /// Set from a signal watcher: the trial ends after the motion in progress, and says so.
  const std::atomic<bool>* interrupted = nullptr;
};

/// Wall and simulated seconds, summed.
struct Durations {
  int occurrences = 0;
  double wall_s = 0, simulated_s = 0;
};

/// One untwist's check (source 000 IV para 5) and what the world's truth says of it.
struct UntwistVerdict {
  bool poor_fit = false;     ///< the procedure's verdict: a mis-grasp
  bool short_side = false;   ///< else: a short side is held
  std::string fit;           ///< the rectangle, in words
  double width_m = 0, height_m = 0;  ///< the rectangle's size: the towel's, as estimated
  bool adjacent = false;     ///< by the truth: two adjacent corners, one in each grip
  double held_side_m = 0, other_side_m = 0;  ///< by the truth, when adjacent
  bool side_right = false;   ///< by the truth, when adjacent: the side held was told right
  /// The check was right: a poor fit on a mis-grasp, or a good one with the side told right.
  bool right() const { return poor_fit ? !adjacent : adjacent && side_right; }
};

/// Where a fold left the corners, by the world's truth (seen from above).
struct FoldCorners {
  std::string step;        ///< first_fold, second_fold
  double paired_m = 0;     ///< the farthest any corner is from its nearest other corner (0 after a perfect first fold)
  double gathered_m = 0;   ///< the farthest any corner is from the four's middle (0 after a perfect second fold)
};

struct TrialResult {
  bool reached = false;       ///< the procedure entered TrialOptions::until, and the truth agrees
  bool two_corners = false;   ///< by the world's truth: two adjacent corners, one in each gripper
  int corners_held = 0;       ///< by the world's truth: corners a gripper holds cloth within 5 cm of
  std::string verdict;        ///< what the truth says of the grippers' hold, in words
  FoldVerdict fold;           ///< by the world's truth: the towel folded in quarters on the stack?
  std::string stopped;        ///< why the trial ended where it did
  std::vector<Step> log;
  // Source 000 section VI's measures, judged by the world's truth:
  int attempts = 0;             ///< corner grasps tried
  int correct_detections = 0;   ///< of them, aimed within 10 cm of a free true corner
  int correct_grasps = 0;       ///< of them, holding cloth within 5 cm of a true corner after closing
  int misses = 0;               ///< found by the procedure itself (pulling taut)
  std::vector<UntwistVerdict> untwists;  ///< every untwist's check, in order
  std::vector<FoldCorners> folds;        ///< after every fold, in order
  int untwist_checks = 0;                ///< pulls taut and looks, over all untwists
  std::map<std::string, int> frames_per_corner;  ///< first_corner, second_corner: views processed
  std::map<std::string, Durations> steps;        ///< per state: occurrences, time spent
  double wall_s = 0, simulated_s = 0;
};

/// Runs one trial against a running cell (tools/run-cell): 0 when it reached `until` and the
/// truth agrees (second_corner: a corner is held; untwist: two adjacent corners, one in each
/// gripper), 1 when not, 2 for a setup error (a key, a graph, a silent world). The result is
/// filled in every case but setup.
int run_trial(const TrialOptions& options, TrialResult& result);

/// The result as text, one line per measure, then the transitions.
std::string to_text(const TrialResult& result);

}  // namespace graspflow::fold
