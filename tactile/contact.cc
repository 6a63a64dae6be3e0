#include "tactile/contact.h"

#include <algorithm>
#include <cmath>

namespace graspflow::tactile {

std::vector<double> pac_energy_per_row(const TactileWindow& w) {
  std::vector<double> energy(w.rows(), 0.0);
  for (int r = 0; r < w.rows(); ++r) {
    double sum = 0, sq = 0;
    for (int i = 0; i < kPacPerRow; ++i) {
      const double v = w.pac[static_cast<size_t>(r) * kPacPerRow + i];
      sum += v;
      sq += v * v;
    }
    const double mean = sum / kPacPerRow;
    energy[r] = std::max(0.0, sq / kPacPerRow - mean * mean);
  }
  return energy;
}

ContactSpan find_contact(const TactileWindow& w, const ContactSettings& s) {
  ContactSpan span;
  const int n = w.rows();
  if (n == 0) {
    span.why = "the window has no rows";
    return span;
  }
  const float floor = *std::min_element(w.pdc.begin(), w.pdc.end());
  int first = -1, last = -1;
  for (int r = 0; r < n; ++r)
    if (w.pdc[r] - floor >= s.press_counts) {
      if (first < 0) first = r;
      last = r;
    }
  if (first < 0) {
    span.why = "the finger never presses (pdc stays within " + std::to_string(s.press_counts) + " counts of its floor)";
    return span;
  }
  span.pressed_begin = first;
  span.pressed_end = last + 1;

  // Smoothed dynamic-pressure energy over the pressed span, and its median.
  const std::vector<double> energy = pac_energy_per_row(w);
  const int half = std::max(0, s.smooth_rows / 2);
  std::vector<double> smooth(n, 0.0);
  for (int r = first; r <= last; ++r) {
    const int a = std::max(first, r - half), b = std::min(last, r + half);
    double sum = 0;
    for (int i = a; i <= b; ++i) sum += energy[i];
    smooth[r] = sum / (b - a + 1);
  }
  std::vector<double> pressed(smooth.begin() + first, smooth.begin() + last + 1);
  std::nth_element(pressed.begin(), pressed.begin() + pressed.size() / 2, pressed.end());
  const double median = pressed[pressed.size() / 2];
  const int cap = first + static_cast<int>(std::lround(s.max_transient_s * w.row_hz));
  int begin = first;
  while (begin <= last && begin < cap && smooth[begin] > s.transient_ratio * median) ++begin;
  int end = last + 1;
  if (s.first_s > 0) end = std::min(end, begin + static_cast<int>(std::lround(s.first_s * w.row_hz)));
  span.begin = begin;
  span.end = end;
  if ((end - begin) < s.min_s * w.row_hz) {
    span.why = "the steady slide lasts " + std::to_string((end - begin) / w.row_hz) + " s, less than " +
               std::to_string(s.min_s) + " s";
    return span;
  }
  span.found = true;
  return span;
}

}  // namespace graspflow::tactile
