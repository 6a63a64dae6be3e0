#include "garment/matching.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "garment/contour.h"

namespace graspflow::garment {

MatchCosts::MatchCosts(const GarmentModel& model, const std::vector<cv::Point2d>& contour, const CostWeights& w)
    : n_(static_cast<int>(contour.size())), m_(model.vertices()) {
  const size_t n = static_cast<size_t>(n_);
  const double length = perimeter(contour);
  // Eq. 3 for every vertex and triple; the angle at j depends on the directions to i and k only.
  std::vector<double> angle(n * n * n);
  for (int i = 0; i < n_; ++i)
    for (int j = 0; j < n_; ++j)
      for (int k = 0; k < n_; ++k)
        angle[(i * n + j) * n + k] = (i == j || j == k) ? 0 : inner_angle(contour[i], contour[j], contour[k]);
  v_.resize(static_cast<size_t>(m_) * n * n * n);
  e_.resize(static_cast<size_t>(m_) * n * n);
  for (int m = 0; m < m_; ++m) {
    const Normal& a = model.vertex_angle(m);
    const Normal& l = model.edge_length(m);
    for (size_t t = 0; t < n * n * n; ++t) v_[m * n * n * n + t] = w.vertex * a.neg_log(angle[t]);
    for (int j = 0; j < n_; ++j)
      for (int k = 0; k < n_; ++k)
        e_[(m * n + j) * n + k] = w.edge * l.neg_log(cv::norm(contour[k] - contour[j]) / length);
  }
  // Eq. 5: each point's angle with its own neighbours on the contour, against a straight line.
  const Normal straight{w.straight, w.straight_variance};
  straight_.resize(n);
  prefix_.assign(n + 1, 0);
  for (int i = 0; i < n_; ++i) {
    straight_[i] =
        w.segment * straight.neg_log(inner_angle(contour[(i + n_ - 1) % n_], contour[i], contour[(i + 1) % n_]));
    prefix_[i + 1] = prefix_[i] + straight_[i];
  }
}

double MatchCosts::segment(int j, int k) const {
  // The range I_{j,k} of Eq. 6: j+1 .. k-1, around the end when j > k.
  if (j < k) return prefix_[k] - prefix_[j + 1];
  return (prefix_[n_] - prefix_[j + 1]) + prefix_[k];
}

double mapping_cost(const MatchCosts& costs, const std::vector<int>& points) {
  const int m = static_cast<int>(points.size());
  double sum = 0;
  for (int v = 0; v < m; ++v) {
    const int i = points[(v + m - 1) % m], j = points[v], k = points[(v + 1) % m];
    sum += costs.vertex(v, i, j, k) + costs.edge(v, j, k) + costs.segment(j, k);
  }
  return sum;
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Algorithm 1 of source 003 on the contour read from point `shift` on (its point 0 is
/// contour[shift]), with f(0) = v_0 and f(r) = v_{M-1}: the best cost, and the mapping in
/// `points` (indices into the unshifted contour). Indices here are 0-based: the text's p_1 is 0.
double algorithm1(const MatchCosts& c, int m_count, int shift, int r, std::vector<double>& t, std::vector<int>& arg,
                  std::vector<int>& points, uint64_t& evaluations) {
  const int n = c.points(), big_m = m_count;
  auto o = [&](int a) { return (a + shift) % n; };
  auto at = [&](int m, int j, int k) { return (static_cast<size_t>(m) * n + j) * n + k; };
  // m = 1 (the text's T^2): vertices 0 and 1 placed, the edge to vertex 2 begun.
  for (int j = 1; j <= r - big_m + 2; ++j)
    for (int k = j + 1; k <= r - big_m + 3; ++k) {
      t[at(1, j, k)] = c.vertex(0, o(r), o(0), o(j)) + c.vertex(1, o(0), o(j), o(k)) + c.edge(big_m - 1, o(r), o(0)) +
                       c.edge(0, o(0), o(j)) + c.edge(1, o(j), o(k)) + c.segment(o(r), o(0)) + c.segment(o(0), o(j)) +
                       c.segment(o(j), o(k));
      ++evaluations;
    }
  for (int m = 2; m <= big_m - 2; ++m)
    for (int j = m; j <= r - big_m + m + 1; ++j)
      for (int k = j + 1; k <= r - big_m + m + 2; ++k) {
        const double local = c.edge(m, o(j), o(k)) + c.segment(o(j), o(k));
        double best = kInf;
        int best_i = -1;
        for (int i = m - 1; i <= j - 1; ++i) {
          const double v = t[at(m - 1, i, j)] + c.vertex(m, o(i), o(j), o(k));
          if (v < best) {
            best = v;
            best_i = i;
          }
          ++evaluations;
        }
        t[at(m, j, k)] = best + local;
        arg[at(m, j, k)] = best_i;
      }
  // The last vertex at r closes the polygon back to vertex 0.
  double best = kInf;
  int best_i = -1;
  for (int i = big_m - 2; i <= r - 1; ++i) {
    const double v = t[at(big_m - 2, i, r)] + c.vertex(big_m - 1, o(i), o(r), o(0));
    if (v < best) {
      best = v;
      best_i = i;
    }
    ++evaluations;
  }
  std::vector<int> idx(big_m);
  idx[0] = 0;
  idx[big_m - 1] = r;
  idx[big_m - 2] = best_i;
  for (int m = big_m - 2; m >= 2; --m) idx[m - 1] = arg[at(m, idx[m], idx[m + 1])];
  points.resize(big_m);
  for (int m = 0; m < big_m; ++m) points[m] = o(idx[m]);
  return best;
}

}  // namespace

MatchResult match(const GarmentModel& model, const std::vector<cv::Point2d>& contour, const CostWeights& w) {
  MatchResult out;
  const int n = static_cast<int>(contour.size()), m = model.vertices();
  if (m < 3 || n < m) return out;
  const MatchCosts costs(model, contour, w);
  std::vector<double> t(static_cast<size_t>(m) * n * n, kInf);
  std::vector<int> arg(t.size(), -1);
  std::vector<int> points;
  out.cost = kInf;
  for (int shift = 0; shift < n; ++shift)
    for (int r = m - 1; r <= n - 1; ++r) {
      const double cost = algorithm1(costs, m, shift, r, t, arg, points, out.evaluations);
      if (cost < out.cost) {
        out.cost = cost;
        out.points = points;
      }
    }
  out.found = true;
  return out;
}

MatchResult match_brute_force(const GarmentModel& model, const std::vector<cv::Point2d>& contour,
                              const CostWeights& w) {
  MatchResult out;
  const int n = static_cast<int>(contour.size()), m = model.vertices();
  if (m < 3 || n < m) return out;
  const MatchCosts costs(model, contour, w);
  out.cost = kInf;
  // Vertex 0 at any point; vertices 1..M-1 at an increasing choice of the N-1 points after it.
  std::vector<int> chosen(m - 1);
  std::vector<int> points(m);
  for (int start = 0; start < n; ++start) {
    for (int i = 0; i < m - 1; ++i) chosen[i] = i + 1;
    for (;;) {
      points[0] = start;
      for (int i = 0; i < m - 1; ++i) points[i + 1] = (start + chosen[i]) % n;
      const double cost = mapping_cost(costs, points);
      ++out.evaluations;
      if (cost < out.cost) {
        out.cost = cost;
        out.points = points;
      }
      // The next combination of M-1 of 1..N-1 in lexicographic order.
      int i = m - 2;
      while (i >= 0 && chosen[i] == n - 1 - (m - 2 - i)) --i;
      if (i < 0) break;
      ++chosen[i];
      for (int k = i + 1; k < m - 1; ++k) chosen[k] = chosen[k - 1] + 1;
    }
  }
  out.found = true;
  return out;
}

std::vector<double> landmark_errors(const GarmentModel& model, const std::vector<cv::Point2d>& found,
                                    const std::vector<cv::Point2d>& truth) {
  const size_t m = truth.size();
  std::vector<double> best;
  double best_sum = std::numeric_limits<double>::infinity();
  for (int s : model.symmetries()) {
    std::vector<double> e(m);
    double sum = 0;
    for (size_t v = 0; v < m; ++v) sum += e[v] = cv::norm(found[(v + s) % m] - truth[v]);
    if (sum < best_sum) {
      best_sum = sum;
      best = std::move(e);
    }
  }
  return best;
}

}  // namespace graspflow::garment
