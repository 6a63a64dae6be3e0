#include "eval/matching.h"

#include <functional>

namespace graspflow::eval {

int max_matching(const std::vector<cv::Point2f>& detections, const std::vector<cv::Point2f>& truths,
                 double max_distance) {
  const size_t n = detections.size(), m = truths.size();
  std::vector<std::vector<size_t>> near(n);
  for (size_t i = 0; i < n; ++i)
    for (size_t j = 0; j < m; ++j)
      if (cv::norm(detections[i] - truths[j]) <= max_distance) near[i].push_back(j);
  std::vector<int> truth_of_match(m, -1);
  int matched = 0;
  for (size_t i = 0; i < n; ++i) {
    std::vector<bool> seen(m, false);
    // Kuhn's augmenting path from detection d.
    const std::function<bool(size_t)> augment = [&](size_t d) {
      for (size_t j : near[d]) {
        if (seen[j]) continue;
        seen[j] = true;
        if (truth_of_match[j] < 0 || augment(static_cast<size_t>(truth_of_match[j]))) {
          truth_of_match[j] = static_cast<int>(d);
          return true;
        }
      }
      return false;
    };
    if (augment(i)) ++matched;
  }
  return matched;
}

void Counts::add(const std::vector<cv::Point2f>& detections, const std::vector<cv::Point2f>& truths,
                 double max_distance) {
  const auto matched = static_cast<uint64_t>(max_matching(detections, truths, max_distance));
  tp += matched;
  fp += detections.size() - matched;
  fn += truths.size() - matched;
}

double Counts::f_beta(double beta) const {
  const double p = precision(), r = recall(), b2 = beta * beta;
  return p + r == 0 ? 0.0 : (1 + b2) * p * r / (b2 * p + r);
}

}  // namespace graspflow::eval
