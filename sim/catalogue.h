// Towels and grips drawn at random within the ranges of source 000's test set (section V: towels
// 32 to 78 cm long and 32 to 48 cm wide, of several colours and stiffnesses), for `graspflow
// synth` and for capture.synthetic_towel's random grip point.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sim/towel.h"

namespace graspflow::sim {

struct NamedColour {
  std::string name;
  cv::Vec3b bgr;
};
/// The towel colours: none of them near the background's green.
const std::vector<NamedColour>& towel_colours();
bool find_colour(const std::string& name, cv::Vec3b& bgr);

TowelSpec random_towel(uint64_t seed);
/// A grip of `kind` on `towel`: a random corner, or a random point of the cloth at least 5 cm
/// from its edges.
GripSpec random_grip(GripKind kind, const TowelSpec& towel, uint64_t seed);

}  // namespace graspflow::sim
