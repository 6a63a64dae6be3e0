// The data generation block of source 003 (section 2.2.2): what of a recording is worth
// classifying. It removes
//   - the approach: rows before the finger presses, i.e. before the static pressure pdc first
//     rises `press_counts` above the recording's lowest pdc (the data set's values are
//     relative to that floor), and the rows after it last does (lifting off);
//   - the transient of the touch and of the switch from position to force control: from the
//     first pressed row, as long as the dynamic pressure's energy (the variance of the 22 pac
//     samples of a row, smoothed over `smooth_rows`) stays above `transient_ratio` times its
//     median over the pressed span; at most `max_transient_s`.
// Before either, glitches are mended: a sample of pdc, tdc, tac or an electrode that lies more
// than `glitch_counts` (400) from the median of itself and its two neighbours on each side is
// replaced by that median. Some recordings carry single rows where nine electrodes at once jump
// by about 3000 counts (cotton's recordings 7, 9, 10 and 11, smooth polypropylene's 3: a read
// error, since no contact moves an electrode that far in 10 ms); left in, one such row makes a
// recording's electrode statistics those of no material. The vibration pac is left as it is.
// What is left is the steady slide. `first_s` > 0 keeps only its first seconds (a short touch,
// as a gripper would classify while it holds the cloth).
#pragma once

#include <string>

#include "tactile/window.h"

namespace graspflow::tactile {

struct ContactSettings {
  double press_counts = 3;
  double transient_ratio = 3;
  int smooth_rows = 10;
  double max_transient_s = 1.0;
  double first_s = 0;
  double min_s = 0.5;  ///< a slide shorter than this is no contact at all
  double glitch_counts = 400;
};

struct ContactSpan {
  int begin = 0, end = 0;     ///< rows [begin, end) of the steady slide
  int pressed_begin = 0;      ///< first pressed row (the transient is [pressed_begin, begin))
  int pressed_end = 0;
  bool found = false;
  std::string why;            ///< when not found
};

ContactSpan find_contact(const TactileWindow& w, const ContactSettings& s);

/// The window with its glitches mended (above); returns how many samples were replaced.
int mend_glitches(TactileWindow& w, double glitch_counts);

/// The data generation block whole: glitches mended, then the steady slide cut out; the span
/// found (its `why` when there is none).
TactileWindow steady_slide(const TactileWindow& w, const ContactSettings& s, ContactSpan& span);

/// The dynamic pressure's energy per row: the variance of its kPacPerRow samples.
std::vector<double> pac_energy_per_row(const TactileWindow& w);

}  // namespace graspflow::tactile
