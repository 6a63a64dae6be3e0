// A pile of rigid objects mixed with towels on a table, seen from above by an RGB-D camera: the
// scenes of source 004 (section III-A, Fig. 1, 5 to 8), for training and testing the rotated-box
// detector (graspflow synth --scene mixed, docs/mixed-piles.md).
//
// How a scene is made: three to seven objects of four everyday shapes (boxes, cans, bottles,
// cups; sizes, colours and masses at random, some coloured like the towels, as source 004
// stresses) are dropped together onto the table as Bullet rigid bodies and left to settle; then
// one to three towels (the cloth of sim/cloth_world.h) fall onto them from above and drape over
// and around them, the objects now fixed solids the cloth cannot enter. Rendered by the scenes'
// rasterizer (sim/render.h) at 640 x 480 from 0.72 to 0.78 m above the table, a Kinect's lens
// (focal 525 px), and the depth through the Kinect model of sim/depth_sensor.h.
//
// What it is not: the towels do not push the objects (the rigid bodies settle before the cloth
// falls, and stay where they are), and no object lies on a towel.
//
// Frame: the camera's, metres, x right, y down, z forward (down onto the table, along gravity).
#pragma once

#include <random>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "engine/diagnostics.h"
#include "mixed/pile.h"

namespace graspflow::sim {

struct MixedPileSettings {
  cv::Size size{640, 480};
  double focal_px = 525;
  int min_objects = 3, max_objects = 7;
  int min_towels = 1, max_towels = 3;
  double towel_coloured_share = 0.3;  ///< objects that take a towel's colour
  /// Let the towels fall by the cloth simulation (seconds); false: no towels (milliseconds).
  bool towels = true;
};

struct MixedPileView {
  cv::Mat bgr;         ///< CV_8UC3
  cv::Mat depth_m;     ///< CV_32F: the sensor's reading, metres, 0 where it has none
  cv::Mat true_depth;  ///< CV_32F: the surface's depth, metres
  /// CV_8U: 0 the table, 1 + i object i, kTowelLabel + j towel j.
  cv::Mat labels;
  mixed::PileTruth truth;
  cv::Matx33d intrinsics;
};
constexpr int kTowelLabel = 200;

/// One scene, drawn from `rng`; the same seed gives the same scene.
Result<MixedPileView> render_mixed_pile(const MixedPileSettings& settings, std::mt19937_64& rng);

}  // namespace graspflow::sim
