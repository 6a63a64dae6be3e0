#include "tactile/features.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <opencv2/core.hpp>

namespace graspflow::tactile {

namespace feature {

double mean(std::span<const float> x) {
  if (x.empty()) return 0;
  double s = 0;
  for (float v : x) s += v;
  return s / x.size();
}

namespace {
// Central moments 2, 3 and 4.
void moments(std::span<const float> x, double& m2, double& m3, double& m4) {
  const double mu = mean(x);
  m2 = m3 = m4 = 0;
  for (float v : x) {
    const double d = v - mu, d2 = d * d;
    m2 += d2;
    m3 += d2 * d;
    m4 += d2 * d2;
  }
  const double n = std::max<size_t>(1, x.size());
  m2 /= n, m3 /= n, m4 /= n;
}

std::vector<float> diff(std::span<const float> x) {
  std::vector<float> d;
  if (x.size() < 2) return d;
  d.reserve(x.size() - 1);
  for (size_t i = 1; i < x.size(); ++i) d.push_back(x[i] - x[i - 1]);
  return d;
}

// Below this variance a signal counts as constant (counts are integers: their variance is
// either 0 or far above it).
constexpr double kFlat = 1e-12;
}  // namespace

double stddev(std::span<const float> x) {
  double m2, m3, m4;
  moments(x, m2, m3, m4);
  return std::sqrt(m2);
}

double skewness(std::span<const float> x) {
  double m2, m3, m4;
  moments(x, m2, m3, m4);
  return m2 > kFlat ? m3 / std::pow(m2, 1.5) : 0.0;
}

double kurtosis(std::span<const float> x) {
  double m2, m3, m4;
  moments(x, m2, m3, m4);
  return m2 > kFlat ? m4 / (m2 * m2) - 3.0 : 0.0;
}

double hjorth_mobility(std::span<const float> x) {
  const double v = stddev(x);
  if (v * v <= kFlat) return 0;
  const std::vector<float> d = diff(x);
  return stddev(d) / v;
}

double hjorth_complexity(std::span<const float> x) {
  const double mx = hjorth_mobility(x);
  if (mx <= 0) return 0;
  const std::vector<float> d = diff(x);
  return hjorth_mobility(d) / mx;
}

double mean_abs_diff(std::span<const float> x) {
  if (x.size() < 2) return 0;
  double s = 0;
  for (size_t i = 1; i < x.size(); ++i) s += std::abs(x[i] - x[i - 1]);
  return s / (x.size() - 1);
}

double slope_per_s(std::span<const float> x, double hz) {
  const size_t n = x.size();
  if (n < 2) return 0;
  const double tm = (n - 1) / 2.0, xm = mean(x);
  double num = 0, den = 0;
  for (size_t i = 0; i < n; ++i) {
    num += (i - tm) * (x[i] - xm);
    den += (i - tm) * (i - tm);
  }
  return num / den * hz;
}

double mean_crossings_per_s(std::span<const float> x, double hz) {
  if (x.size() < 2) return 0;
  const double mu = mean(x);
  int crossings = 0;
  int last = 0;  // the sign of the last sample off the mean
  for (float v : x) {
    const int sign = v > mu ? 1 : v < mu ? -1 : 0;
    if (sign != 0) {
      if (last != 0 && sign != last) ++crossings;
      last = sign;
    }
  }
  return crossings * hz / x.size();
}

double correlation(std::span<const float> a, std::span<const float> b) {
  const size_t n = std::min(a.size(), b.size());
  if (n < 2) return 0;
  const double ma = mean(a.first(n)), mb = mean(b.first(n));
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < n; ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return saa > kFlat && sbb > kFlat ? sab / std::sqrt(saa * sbb) : 0.0;
}

std::vector<double> welch_psd(std::span<const float> x, int segment) {
  std::vector<double> psd(segment / 2 + 1, 0.0);
  if (static_cast<int>(x.size()) < segment) segment = static_cast<int>(x.size()) & ~1;
  if (segment < 8) return psd;
  psd.assign(segment / 2 + 1, 0.0);
  std::vector<float> window(segment);
  double window_power = 0;
  for (int i = 0; i < segment; ++i) {
    window[i] = static_cast<float>(0.5 - 0.5 * std::cos(2 * std::numbers::pi * i / (segment - 1)));
    window_power += window[i] * window[i];
  }
  cv::Mat in(1, segment, CV_32F), out;
  int count = 0;
  for (size_t start = 0; start + segment <= x.size(); start += segment / 2) {
    double mu = 0;
    for (int i = 0; i < segment; ++i) mu += x[start + i];
    mu /= segment;
    for (int i = 0; i < segment; ++i) in.at<float>(i) = static_cast<float>((x[start + i] - mu) * window[i]);
    cv::dft(in, out, cv::DFT_COMPLEX_OUTPUT);
    for (int k = 0; k <= segment / 2; ++k) {
      const cv::Vec2f c = out.at<cv::Vec2f>(k);
      psd[k] += (c[0] * c[0] + c[1] * c[1]) / window_power;
    }
    ++count;
  }
  for (double& p : psd) p /= std::max(1, count);
  return psd;
}

double band_power(const std::vector<double>& psd, double bin_hz, double lo_hz, double hi_hz) {
  double s = 0;
  for (size_t k = 1; k < psd.size(); ++k) {
    const double f = k * bin_hz;
    if (f >= lo_hz && f < hi_hz) s += psd[k];
  }
  return s;
}

double spectral_centroid_hz(const std::vector<double>& psd, double bin_hz) {
  double s = 0, sf = 0;
  for (size_t k = 1; k < psd.size(); ++k) s += psd[k], sf += psd[k] * k * bin_hz;
  return s > 0 ? sf / s : 0.0;
}

double spectral_rolloff_hz(const std::vector<double>& psd, double bin_hz, double fraction) {
  double total = 0;
  for (size_t k = 1; k < psd.size(); ++k) total += psd[k];
  if (total <= 0) return 0;
  double s = 0;
  for (size_t k = 1; k < psd.size(); ++k) {
    s += psd[k];
    if (s >= fraction * total) return k * bin_hz;
  }
  return (psd.size() - 1) * bin_hz;
}

double spectral_flatness(const std::vector<double>& psd) {
  double log_sum = 0, sum = 0;
  int n = 0;
  for (size_t k = 1; k < psd.size(); ++k) {
    const double p = psd[k] + 1e-12;
    log_sum += std::log(p);
    sum += p;
    ++n;
  }
  return n > 0 && sum > 0 ? std::exp(log_sum / n) / (sum / n) : 0.0;
}

}  // namespace feature

namespace {

constexpr int kPacSegment = 256;  // 116 ms at 2.2 kHz: bins of 8.6 Hz
// Ten log-spaced bands from the first bin to Nyquist (1.1 kHz).
constexpr double kBandEdges[] = {8.6, 14.2, 23.4, 38.6, 63.6, 105, 173, 285, 470, 775, 1100.1};
const char* const kStatNames[] = {"mean", "std", "range", "skewness", "kurtosis", "mobility",
                                  "complexity", "mean_abs_diff", "slope_per_s", "crossings_per_s"};

void add_stats(std::vector<float>& out, std::span<const float> x, double hz) {
  using namespace feature;
  const auto [lo, hi] = std::minmax_element(x.begin(), x.end());
  const double range = x.empty() ? 0.0 : *hi - *lo;
  for (double v : {mean(x), stddev(x), range, skewness(x), kurtosis(x), hjorth_mobility(x), hjorth_complexity(x),
                   mean_abs_diff(x), slope_per_s(x, hz), mean_crossings_per_s(x, hz)})
    out.push_back(static_cast<float>(v));
}

std::vector<std::string> make_names() {
  std::vector<std::string> names;
  std::vector<std::string> channels = {"pdc", "tdc", "tac", "pac"};
  for (int e = 1; e <= kElectrodes; ++e) channels.push_back("ele" + std::to_string(e));
  for (const auto& c : channels)
    for (const char* s : kStatNames) names.push_back(c + "." + s);
  for (size_t b = 0; b + 1 < std::size(kBandEdges); ++b)
    names.push_back("pac.log_band_" + std::to_string(static_cast<int>(kBandEdges[b])) + "_" +
                    std::to_string(static_cast<int>(kBandEdges[b + 1])) + "hz");
  for (const char* s : {"pac.centroid_hz", "pac.rolloff85_hz", "pac.flatness", "pac.log_power"}) names.push_back(s);
  for (int e = 1; e <= kElectrodes; ++e) names.push_back("ele" + std::to_string(e) + ".share");
  for (const char* s : {"cross.electrode_unevenness", "cross.pdc_electrodes_corr", "cross.pdc_tac_corr",
                        "cross.vibration_per_pressure"})
    names.push_back(s);
  return names;
}

}  // namespace

const std::vector<std::string>& feature_names() {
  static const std::vector<std::string> names = make_names();
  return names;
}

std::vector<float> features(const TactileWindow& w) {
  using namespace feature;
  std::vector<float> out;
  out.reserve(feature_names().size());
  const double pac_hz = w.row_hz * kPacPerRow;
  add_stats(out, w.pdc, w.row_hz);
  add_stats(out, w.tdc, w.row_hz);
  add_stats(out, w.tac, w.row_hz);
  add_stats(out, w.pac, pac_hz);
  std::vector<std::vector<float>> electrode(kElectrodes, std::vector<float>(w.rows()));
  std::vector<float> electrode_sum(w.rows(), 0.f);
  for (int r = 0; r < w.rows(); ++r)
    for (int e = 0; e < kElectrodes; ++e) {
      electrode[e][r] = w.electrode(r, e);
      electrode_sum[r] += w.electrode(r, e);
    }
  for (const auto& x : electrode) add_stats(out, x, w.row_hz);

  const std::vector<double> psd = welch_psd(w.pac, kPacSegment);
  const double bin_hz = pac_hz / kPacSegment;
  for (size_t b = 0; b + 1 < std::size(kBandEdges); ++b)
    out.push_back(static_cast<float>(std::log10(1e-6 + band_power(psd, bin_hz, kBandEdges[b], kBandEdges[b + 1]))));
  double total = 0;
  for (size_t k = 1; k < psd.size(); ++k) total += psd[k];
  out.push_back(static_cast<float>(spectral_centroid_hz(psd, bin_hz)));
  out.push_back(static_cast<float>(spectral_rolloff_hz(psd, bin_hz, 0.85)));
  out.push_back(static_cast<float>(spectral_flatness(psd)));
  out.push_back(static_cast<float>(std::log10(1e-6 + total)));

  std::vector<double> means(kElectrodes);
  double mean_sum = 0;
  for (int e = 0; e < kElectrodes; ++e) mean_sum += means[e] = std::abs(mean(electrode[e]));
  double sq = 0;
  for (int e = 0; e < kElectrodes; ++e) {
    out.push_back(static_cast<float>(mean_sum > 0 ? means[e] / mean_sum : 0.0));
    sq += (means[e] - mean_sum / kElectrodes) * (means[e] - mean_sum / kElectrodes);
  }
  out.push_back(static_cast<float>(mean_sum > 0 ? std::sqrt(sq / kElectrodes) / (mean_sum / kElectrodes) : 0.0));
  out.push_back(static_cast<float>(correlation(w.pdc, electrode_sum)));
  out.push_back(static_cast<float>(correlation(w.pdc, w.tac)));
  // +1 count: the data set's pressure is relative to its floor and may be 0.
  out.push_back(static_cast<float>(stddev(w.pac) / (1.0 + std::abs(mean(w.pdc)))));
  for (float& v : out)
    if (!std::isfinite(v)) v = 0;
  return out;
}

}  // namespace graspflow::tactile
