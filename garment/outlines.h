// Outlines of spread garments drawn at random, with their true landmarks: what the simulated
// data set of spread garments (graspflow synth --scene garments) is made from.
//
// Each category is a parametric outline in centimetres (towel: 32 to 78 by 32 to 48 cm, as
// source 000's towels; trousers, short- and long-sleeved shirts of children's to adults' sizes)
// whose landmarks are the corners of the polygonal model (garment/model.h). Between landmarks the
// outline is what a garment spread by hand shows: edges that wave a few millimetres, corners
// rounded by a few millimetres, a neckline that dips between the shoulders, a crotch and armpits
// that are rounded. The landmark is the outline's point nearest to where the two edges would
// meet: where an annotator clicks on the garment's visible edge. Everything is drawn from the generator given, so an outline is its seed's.
#pragma once

#include <random>
#include <string>

#include "garment/model.h"

namespace graspflow::garment {

struct SpreadGarment {
  LabelledOutline shape;  ///< in centimetres, clockwise on the image (y down), about the origin
  double width_cm = 0, height_cm = 0;
};

/// A garment of `category` (one of categories()), placed about the origin and turned by up to
/// `max_turn_deg` either way.
Result<SpreadGarment> random_garment(const std::string& category, std::mt19937_64& rng, double max_turn_deg = 20);

}  // namespace graspflow::garment
