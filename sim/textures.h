// The simulated scenes' materials drawn at random: smooth noise, a wooden table, cloth colours.
// Shared by the spread garments (sim/spread_garment.h) and the mixed piles (sim/mixed_pile.h).
#pragma once

#include <random>

#include <opencv2/core.hpp>

namespace graspflow::sim {

/// A number drawn uniformly from [lo, hi).
double uniform(std::mt19937_64& rng, double lo, double hi);

/// Smooth noise of about unit spread: normal values on a grid `cell` px apart, interpolated
/// (CV_32F).
cv::Mat smooth_noise(cv::Size size, double cell, std::mt19937_64& rng);

/// Wooden planks along x: a tint per plank, grain that waves along it, dark joints, a few knots
/// (CV_32FC3, BGR 0..255).
cv::Mat wood(cv::Size size, std::mt19937_64& rng);

/// A cloth colour well away from the table's browns (hue 5 to 28 of OpenCV's 180): a garment
/// of the table's colour is not told from it by colour (docs/garments.md, limits).
cv::Vec3f cloth_colour(std::mt19937_64& rng);

}  // namespace graspflow::sim
