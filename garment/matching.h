// Matching a polygonal model to an observed contour (source 003, sections 4.2.2 and 4.2.3).
//
// The contour's points p_1..p_N (clockwise, simplified) are mapped to the model's vertices
// v_1..v_M: every vertex gets one point, in the same clockwise order, and every other point
// lies on a segment. A mapping costs the sum over vertices of
//   V (Eq. 3)  -lambda_V log N(inner angle at the vertex's point; mu_m, sigma_m^2)
//   E (Eq. 4)  -lambda_E log N(|p_j p_k| / perimeter; nu_m, tau_m^2), the edge to the next vertex
//   S (Eq. 5)  -lambda_S sum log N(angle at each point between; xi = pi, phi^2 = pi^2 / 16)
// with lambda_V = 1, lambda_E = 1/3, lambda_S = 1 as the text sets them. Algorithm 1 finds the
// best mapping with f(p_1) = v_1 and f(p_r) = v_M by dynamic programming in O(N^3 M); it is run
// for every shift of the contour and every r, so the result is the global optimum, O(N^5 M).
//
//   const MatchResult best = match(model, simplify(clockwise(contour), model.topology().contour_points));
//   best.points[m]   // the contour point mapped to vertex m
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "garment/model.h"

namespace graspflow::garment {

struct CostWeights {
  double vertex = 1;          ///< lambda_V
  double edge = 1.0 / 3;      ///< lambda_E
  double segment = 1;         ///< lambda_S
  double straight = CV_PI;    ///< xi
  double straight_variance = CV_PI * CV_PI / 16;  ///< phi^2
};

/// The three costs on one contour, each computed once (the tables the algorithm reads).
class MatchCosts {
 public:
  MatchCosts(const GarmentModel& model, const std::vector<cv::Point2d>& contour, const CostWeights& w = {});

  int points() const { return n_; }
  /// Eq. 3: the angle at contour point j between i and k, matched to vertex m.
  double vertex(int m, int i, int j, int k) const { return v_[(static_cast<size_t>(m) * n_ + i) * n_ * n_ + j * n_ + k]; }
  /// Eq. 4: the segment from j to k matched to edge m (vertex m to m+1).
  double edge(int m, int j, int k) const { return e_[(static_cast<size_t>(m) * n_ + j) * n_ + k]; }
  /// Eq. 5: the points strictly between j and k, clockwise, on a straight line.
  double segment(int j, int k) const;

 private:
  int n_ = 0, m_ = 0;
  std::vector<double> v_, e_;
  std::vector<double> straight_;  ///< per point, its term of Eq. 5
  std::vector<double> prefix_;    ///< prefix sums of straight_
};

struct MatchResult {
  std::vector<int> points;   ///< per model vertex, the index of its contour point
  double cost = 0;
  uint64_t evaluations = 0;  ///< terms T^m_{j,k} + V + E + S evaluated (the O(N^5 M) count)
  bool found = false;        ///< false when the contour has fewer points than the model vertices
};

/// The cost of one mapping (Eq. 3 to 5 summed), `points` clockwise from vertex 0.
double mapping_cost(const MatchCosts& costs, const std::vector<int>& points);

/// The globally best mapping, by Algorithm 1 for every shift and every r.
MatchResult match(const GarmentModel& model, const std::vector<cv::Point2d>& contour, const CostWeights& w = {});

/// The same by enumerating all N * C(N-1, M-1) mappings (Eq. 2): for tests on small N.
MatchResult match_brute_force(const GarmentModel& model, const std::vector<cv::Point2d>& contour,
                              const CostWeights& w = {});

/// The distance of each found landmark to the true one (both clockwise in the model's order),
/// under whichever of the model's symmetries (a towel's half turn) makes their mean least: a
/// labelling the matching cannot tell from the true one is not an error.
std::vector<double> landmark_errors(const GarmentModel& model, const std::vector<cv::Point2d>& found,
                                    const std::vector<cv::Point2d>& truth);

}  // namespace graspflow::garment
