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

namespace {
// One channel of `rows` samples, `stride` apart from `first`.
int mend_channel(std::vector<float>& v, size_t first, size_t stride, int rows, double limit) {
  int mended = 0;
  std::vector<float> original(rows);
  for (int r = 0; r < rows; ++r) original[r] = v[first + r * stride];
  for (int r = 0; r < rows; ++r) {
    float around[5];
    int n = 0;
    for (int k = std::max(0, r - 2); k <= std::min(rows - 1, r + 2); ++k) around[n++] = original[k];
    std::nth_element(around, around + n / 2, around + n);
    const float median = around[n / 2];
    if (std::abs(original[r] - median) > limit) {
      v[first + r * stride] = median;
      ++mended;
    }
  }
  return mended;
}
}  // namespace

int mend_glitches(TactileWindow& w, double glitch_counts) {
  if (!(glitch_counts > 0)) return 0;
  const int rows = w.rows();
  int mended = 0;
  for (std::vector<float>* channel : {&w.pdc, &w.tdc, &w.tac}) mended += mend_channel(*channel, 0, 1, rows, glitch_counts);
  for (int e = 0; e < kElectrodes; ++e) mended += mend_channel(w.electrodes, e, kElectrodes, rows, glitch_counts);
  return mended;
}

TactileWindow steady_slide(const TactileWindow& w, const ContactSettings& s, ContactSpan& span) {
  TactileWindow mended = w;
  mend_glitches(mended, s.glitch_counts);
  span = find_contact(mended, s);
  return span.found ? mended.slice(span.begin, span.end) : TactileWindow{};
}

}  // namespace graspflow::tactile
