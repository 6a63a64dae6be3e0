// Features of a tactile window (source 003 section 2.2.2's second block; docs/tactile.md names
// each with its formula and source).
//
// Per channel (pdc, tdc, tac, pac and the 19 electrodes), statistics of the whole response:
// mean, standard deviation, range, skewness, kurtosis, Hjorth's mobility and complexity, the
// mean absolute first difference, the linear trend and the rate of mean crossings. For the
// dynamic pressure pac (2.2 kHz, where texture shows as vibration) its Welch spectrum: log
// power in ten bands, centroid, 85 % roll-off, flatness and total power. Across channels: each
// electrode's share of the electrodes' mean response (where on the fingertip the contact is),
// how unevenly the electrodes respond, the correlation of pressure with the electrodes and with
// temperature, and the vibration per unit of pressure (a friction-like ratio).
#pragma once

#include <span>
#include <string>
#include <vector>

#include "tactile/window.h"

namespace graspflow::tactile {

/// The names of the features, in the order features() returns them ("pdc.mean", ...).
const std::vector<std::string>& feature_names();

/// The feature vector of a window (feature_names().size() values, all finite).
std::vector<float> features(const TactileWindow& w);

// The single features, exposed for tests and for docs/tactile.md's formulas. `hz` is the
// sample rate of x.
namespace feature {
double mean(std::span<const float> x);
double stddev(std::span<const float> x);              ///< population standard deviation
double skewness(std::span<const float> x);            ///< m3 / m2^1.5; 0 for a constant
double kurtosis(std::span<const float> x);            ///< excess: m4 / m2^2 - 3; 0 for a constant
double hjorth_mobility(std::span<const float> x);     ///< sqrt(var(x') / var(x))
double hjorth_complexity(std::span<const float> x);   ///< mobility(x') / mobility(x)
double mean_abs_diff(std::span<const float> x);       ///< mean |x[i+1] - x[i]|
double slope_per_s(std::span<const float> x, double hz);         ///< least-squares trend
double mean_crossings_per_s(std::span<const float> x, double hz);
double correlation(std::span<const float> a, std::span<const float> b);  ///< Pearson; 0 when either is constant

/// Welch's power spectrum: Hann segments of `segment` samples, half overlapping; bin k is at
/// k * hz / segment.
std::vector<double> welch_psd(std::span<const float> x, int segment);
double band_power(const std::vector<double>& psd, double bin_hz, double lo_hz, double hi_hz);
double spectral_centroid_hz(const std::vector<double>& psd, double bin_hz);
double spectral_rolloff_hz(const std::vector<double>& psd, double bin_hz, double fraction);
double spectral_flatness(const std::vector<double>& psd);  ///< geometric / arithmetic mean, bins 1..
}  // namespace feature

}  // namespace graspflow::tactile
