#include "sim/catalogue.h"

#include <random>

namespace graspflow::sim {

const std::vector<NamedColour>& towel_colours() {
  static const std::vector<NamedColour> colours{
      {"red", {40, 50, 200}},     {"pink", {200, 180, 240}}, {"white", {235, 235, 235}}, {"blue", {190, 90, 30}},
      {"navy", {110, 40, 20}},    {"yellow", {40, 210, 235}}, {"orange", {30, 130, 240}}, {"purple", {150, 50, 120}},
      {"beige", {170, 200, 220}}, {"grey", {140, 140, 140}},
  };
  return colours;
}

bool find_colour(const std::string& name, cv::Vec3b& bgr) {
  for (const auto& c : towel_colours())
    if (c.name == name) return bgr = c.bgr, true;
  return false;
}

TowelSpec random_towel(uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  TowelSpec t;
  t.width_m = 0.32 + 0.16 * unit(rng);
  t.length_m = std::max(t.width_m, 0.32 + 0.46 * unit(rng));
  t.mass_kg = 0.9 * t.width_m * t.length_m + 0.05;  // terry cloth, about 900 g/m^2 with hems
  t.stretch = 0.8 + 0.2 * unit(rng);
  t.bending_length_m = 0.02 + 0.02 * unit(rng);  // Peirce: medium to heavy woven cloth
  const int pattern = static_cast<int>(unit(rng) * 3);
  t.pattern = pattern == 0 ? Pattern::Plain : pattern == 1 ? Pattern::Stripes : Pattern::Checks;
  const auto& colours = towel_colours();
  const size_t a = static_cast<size_t>(unit(rng) * colours.size()) % colours.size();
  const size_t b = (a + 1 + static_cast<size_t>(unit(rng) * (colours.size() - 1))) % colours.size();
  t.colour_a = colours[a].bgr;
  t.colour_b = colours[b].bgr;
  t.hem = 0.6 + 0.4 * unit(rng);  // drawn last: the other draws stay as they were
  return t;
}

GripSpec random_grip(GripKind kind, const TowelSpec& towel, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  GripSpec g;
  g.kind = kind;
  g.corner = static_cast<int>(unit(rng) * 4) % 4;
  g.point_uv = {0.05 + (towel.width_m - 0.1) * unit(rng), 0.05 + (towel.length_m - 0.1) * unit(rng)};
  return g;
}

}  // namespace graspflow::sim
