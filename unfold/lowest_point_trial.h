// One lowest-point trial in the simulated cell (docs/hanging.md, "In the cell"): source 003's
// first regrasp of a garment hanging from one gripper (section 3.3.1), closed through the real
// drivers. The right gripper holds a towel at a random point (graspflow-world --scene hanging);
// the procedure lifts it in front of the Kinect-like camera level with the hanging area, lets
// it settle and takes a picture; graphs/cell_lowest_point.yaml, run live beside it, plans the
// grasp at the lowest point (the cone from where the right arm's driver says its tool is, mean
// shift, the plane of least error) and checks it against the left arm's reach; out of reach, the
// holding wrist turns the towel (source 003: "the holding arm rotates the garment") and looks
// again. The left gripper then takes the grasp (signed commands), and the right lets go, so that
// the towel hangs from its lowest point, as source 003's unfolding begins.
//
// The verdict is the world's truth alone: at the picture, the towel's lowest node L (along the
// robot's vertical, as source 003 finds it); after the closing, the nodes the left gripper
// holds. The towel is held by its lowest point when a held node lay no more than
// `lowest_within_m` above L at the picture (a hem hanging level is lowest all along it, so the
// height is the measure; the 3-D distance to L is reported beside it), and the left gripper
// still holds the towel once the right has let go and it has settled.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/graph_file.h"

namespace graspflow::unfold {

struct LowestPointOptions {
  std::string key_file;
  std::string graph = "graphs/cell_lowest_point.yaml";  ///< the lowest point on the world's RGB-D camera
  Overrides graph_overrides;                            ///< its lcm.url is the procedure's too
  std::string world = "WORLD";
  std::string camera = "hanging_rgbd";
  std::string left_arm = "GRASPFLOW_LEFT_ARM", right_arm = "GRASPFLOW_RIGHT_ARM";
  std::string left_gripper = "GRASPFLOW_LEFT_GRIPPER", right_gripper = "GRASPFLOW_RIGHT_GRIPPER";
  std::string plan_channel = "GRASPFLOW_GRASP_PLAN";
  /// Where the towel is held up to be seen: the hanging place, high enough that a towel held by
  /// any point clears the tables (graspflow fold's, docs/folding.md).
  std::vector<double> hanging{0.7, 0.0, 1.65};
  int max_views = 4;      ///< looks at most; between them the holding wrist turns the towel
  double turn_deg = 45;   ///< the turn between looks
  double speed = 0.3;     ///< arm speed between places, m/s
  double lowest_within_m = 0.03;  ///< a held node at most this far above the true lowest point holds the towel by it
  const std::atomic<bool>* interrupted = nullptr;
};

/// What happened, by the world's truth where it says "true".
struct LowestPointResult {
  int views = 0;                 ///< pictures taken
  bool planned = false;          ///< the graph planned a grasp within the left arm's reach
  std::string plan;              ///< the grasp taken, or why none was, in words
  double aim_error_m = -1;       ///< true: the grasp point's distance from the towel's lowest point at that picture
  bool closed_on_cloth = false;  ///< true: the left gripper holds cloth after closing
  double lowest_gap_m = -1;      ///< true: the lowest held node's height above the lowest point (at the picture)
  double lowest_distance_m = -1; ///< true: the held node nearest the lowest point, how far from it in 3-D
  bool held_after_release = false;  ///< true: the towel hangs from the left gripper once the right let go
  bool by_lowest_point = false;  ///< true: both the above, the gap within lowest_within_m
  std::string verdict;           ///< the truth's verdict in words
  std::string stopped;           ///< why the trial ended where it did, when it did not finish
  std::vector<std::string> log;  ///< each step, in order
  double wall_s = 0, simulated_s = 0;
};

/// Runs one trial against a running cell (tools/run-cell --scene hanging): 0 when the truth says
/// the towel is held by its lowest point, 1 when not, 2 for a setup error (a key, a graph, a
/// silent world). The result is filled in every case but setup.
int run_lowest_point_trial(const LowestPointOptions& options, LowestPointResult& result);

/// The result as text: the verdict, each measure on its own line, then the steps.
std::string to_text(const LowestPointResult& result);

}  // namespace graspflow::unfold
