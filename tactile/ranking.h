// Ranking features by how well they tell the classes apart (source 003: "features can be sorted
// and filtered ... according to their p-value").
//
// The test is Kruskal-Wallis's H over all classes at once: a rank test, so that a feature's
// scale and the long tails of tactile statistics (a kurtosis, a spectral ratio) do not matter,
// and one p-value per feature rather than one per pair. p is the chi-squared survival function
// of H with (classes - 1) degrees of freedom (Boost.Math). On 20 well-separated classes many
// p-values are far below 1e-300 and round to 0, so features are ordered by H, which for a
// fixed number of classes orders them exactly as p does.
#pragma once

#include <vector>

namespace graspflow::tactile {

struct FeatureRank {
  int feature = 0;  ///< column index
  double h = 0;     ///< Kruskal-Wallis H, corrected for ties
  double p = 1;     ///< its p-value
};

/// H and p of one feature: `values[i]` of sample i, whose class is `labels[i]` (0..classes-1).
FeatureRank kruskal_wallis(const std::vector<float>& values, const std::vector<int>& labels, int classes);

/// Every column of `rows` (samples x features), most telling first.
std::vector<FeatureRank> rank_features(const std::vector<std::vector<float>>& rows, const std::vector<int>& labels,
                                       int classes);

}  // namespace graspflow::tactile
