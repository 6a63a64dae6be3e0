// A tactile window: a stretch of one fingertip's readings, the unit the fabric classifier
// works on. A recording read from a file, a live sensor's message (graspflow_msgs.tactile_t)
// and a cut of either are all windows, so that a graph cannot tell them apart.
//
// The channels are those of a SynTouch BioTac (docs/tactile.md), sampled per row at
// `row_hz` (100 Hz): static pressure pdc, static and dynamic temperature tdc and tac, the 19
// electrode impedances, and the dynamic pressure pac at `pac_per_row` samples per row (2.2 kHz).
// Values are the sensor's raw counts (12-bit), as the data set stores them.
#pragma once

#include <string>
#include <vector>

namespace graspflow::tactile {

inline constexpr int kElectrodes = 19;
inline constexpr int kPacPerRow = 22;
inline constexpr double kRowHz = 100;

struct TactileWindow {
  std::string source;   ///< the file or the sender it came from, for messages
  int material = -1;    ///< the true class when a recording says so (1-based data-set id), -1 when unknown
  int trial = -1;       ///< the recording's number within its material, -1 when unknown
  double start_s = 0;   ///< where the window starts in its recording
  double row_hz = kRowHz;
  std::vector<float> pdc, tdc, tac;  ///< one value per row
  std::vector<float> pac;            ///< kPacPerRow values per row, in time order
  std::vector<float> electrodes;     ///< kElectrodes values per row, row-major

  int rows() const { return static_cast<int>(pdc.size()); }
  double duration_s() const { return rows() / row_hz; }
  float electrode(int row, int e) const { return electrodes[static_cast<size_t>(row) * kElectrodes + e]; }
  /// Rows [begin, end) of this window, as a window of their own.
  TactileWindow slice(int begin, int end) const;
};

}  // namespace graspflow::tactile
