// A garment spread on a wooden table, seen from above: the images of the simulated data set of
// spread garments (graspflow synth --scene garments, docs/garments.md), drawn as source 003's
// data set was shot (bird's-eye, 1280 x 1024, about 0.09 cm per pixel).
//
// The garment is an outline of garment/outlines.h, filled with a cloth's colour and weave (plain,
// striped or checked), shaded by soft wrinkles that run across it, with a darker rim where its
// edge curls down; the table is wood: planks with grain that waves along them, knots, varying
// tint. Then the camera: a slight blur and sensor noise. The truth is the landmarks in pixels.
//
// What it is not: the outline is not laid by the cloth simulation (sim/cloth_world.h has
// rectangular cloths only), so wrinkles are shading and the edge's waves are drawn, not made by
// physics; and there is no perspective (a bird's-eye camera far above a flat table).
#pragma once

#include <random>

#include <opencv2/core.hpp>

#include "garment/outlines.h"

namespace graspflow::sim {

struct SpreadGarmentView {
  cv::Mat bgr;
  garment::LabelledOutline truth;  ///< landmarks and outline in pixels
  double cm_per_px = 0;
  std::string cloth;               ///< the cloth drawn: "plain", "stripes" or "checks", and its colour
};

struct SpreadGarmentCamera {
  cv::Size size{1280, 1024};
  double cm_per_px = 0.09;
  double margin = 0.05;  ///< the garment keeps this share of the image's width and height from its border
  /// Lay the garment by the cloth simulation (a second or two); false: draw it flat (milliseconds).
  bool cloth_simulation = true;
};

/// Draws `category` at random until one fits the view with its margin (at most 200 tries; an
/// error then), lays it at a random place and renders it.
Result<SpreadGarmentView> render_spread_garment(const std::string& category, const SpreadGarmentCamera& camera,
                                                std::mt19937_64& rng);

}  // namespace graspflow::sim
