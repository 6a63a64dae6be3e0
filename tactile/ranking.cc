#include "tactile/ranking.h"

#include <algorithm>
#include <numeric>

#include <boost/math/distributions/chi_squared.hpp>

namespace graspflow::tactile {

FeatureRank kruskal_wallis(const std::vector<float>& values, const std::vector<int>& labels, int classes) {
  FeatureRank r;
  const size_t n = values.size();
  if (n < 2 || classes < 2) return r;
  std::vector<size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return values[a] < values[b]; });
  // Mid-ranks for ties, and the tie correction's sum of (t^3 - t).
  std::vector<double> rank(n);
  double ties = 0;
  for (size_t i = 0; i < n;) {
    size_t j = i;
    while (j + 1 < n && values[order[j + 1]] == values[order[i]]) ++j;
    const double mid = (i + j) / 2.0 + 1.0;
    for (size_t k = i; k <= j; ++k) rank[order[k]] = mid;
    const double t = static_cast<double>(j - i + 1);
    ties += t * t * t - t;
    i = j + 1;
  }
  std::vector<double> sum(classes, 0.0);
  std::vector<int> count(classes, 0);
  for (size_t i = 0; i < n; ++i) sum[labels[i]] += rank[i], ++count[labels[i]];
  const double N = static_cast<double>(n);
  double h = 0;
  int groups = 0;
  for (int c = 0; c < classes; ++c)
    if (count[c] > 0) {
      h += sum[c] * sum[c] / count[c];
      ++groups;
    }
  h = 12.0 / (N * (N + 1)) * h - 3.0 * (N + 1);
  const double correction = 1.0 - ties / (N * N * N - N);
  if (correction <= 0 || groups < 2) return r;  // every value equal: tells nothing
  r.h = std::max(0.0, h / correction);
  r.p = boost::math::cdf(boost::math::complement(boost::math::chi_squared(groups - 1), r.h));
  return r;
}

std::vector<FeatureRank> rank_features(const std::vector<std::vector<float>>& rows, const std::vector<int>& labels,
                                       int classes) {
  std::vector<FeatureRank> ranks;
  if (rows.empty()) return ranks;
  const size_t features = rows[0].size();
  std::vector<float> column(rows.size());
  for (size_t f = 0; f < features; ++f) {
    for (size_t i = 0; i < rows.size(); ++i) column[i] = rows[i][f];
    FeatureRank r = kruskal_wallis(column, labels, classes);
    r.feature = static_cast<int>(f);
    ranks.push_back(r);
  }
  std::stable_sort(ranks.begin(), ranks.end(), [](const FeatureRank& a, const FeatureRank& b) { return a.h > b.h; });
  return ranks;
}

}  // namespace graspflow::tactile
