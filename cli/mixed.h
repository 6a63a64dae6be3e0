// Objects mixed with towels (source 004; docs/mixed-piles.md): the simulated RGB-D data set
// (graspflow synth --scene mixed) and the overlap measures of Fig. 4 (graspflow detector
// overlaps).
#pragma once

#include <cstdint>
#include <string>

namespace graspflow::cli {

struct MixedSynthCommand {
  std::string out;
  std::string splits = "700,100,200";  ///< images of train, val, test
  uint64_t seed = 1;
  int width = 640, height = 480;
  int jobs = 0;
  bool towels = true;
};
int mixed_synth(const MixedSynthCommand& command);

struct OverlapCurveCommand {
  std::string out;   ///< a table (TSV) of every measure against the angle
  std::string plot;  ///< a PNG drawn from it by gnuplot; empty for none
};
int overlap_curve(const OverlapCurveCommand& command);

}  // namespace graspflow::cli
