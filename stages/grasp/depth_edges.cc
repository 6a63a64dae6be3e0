#include "stages/grasp/depth_edges.h"

#include <algorithm>
#include <array>
#include <cmath>

#include <opencv2/imgproc.hpp>
#include <opencv2/ximgproc.hpp>

namespace graspflow::vision {

namespace {

const std::array<cv::Point, 8> kAround = {cv::Point{1, 0}, {1, 1}, {0, 1}, {-1, 1}, {-1, 0}, {-1, -1}, {0, -1}, {1, -1}};

bool on(const cv::Mat& m, cv::Point p) {
  return p.x >= 0 && p.y >= 0 && p.x < m.cols && p.y < m.rows && m.at<uint8_t>(p) != 0;
}

int neighbours(const cv::Mat& skeleton, cv::Point p) {
  int n = 0;
  for (const cv::Point& d : kAround) n += on(skeleton, p + d);
  return n;
}

/// The depth image as Canny sees it: `step` metres a grey level from the garment's nearest
/// point, the background (and holes) at 255.
cv::Mat depth_levels(const DepthImage& depth, const cv::Mat& mask, double step) {
  float nearest = 0;
  for (int y = 0; y < depth.metres.rows; ++y)
    for (int x = 0; x < depth.metres.cols; ++x) {
      const float z = depth.metres.at<float>(y, x);
      if (z > 0 && (mask.empty() || mask.at<uint8_t>(y, x)) && (nearest == 0 || z < nearest)) nearest = z;
    }
  cv::Mat levels(depth.metres.size(), CV_8U, cv::Scalar(255));
  for (int y = 0; y < depth.metres.rows; ++y)
    for (int x = 0; x < depth.metres.cols; ++x) {
      const float z = depth.metres.at<float>(y, x);
      if (z > 0 && (mask.empty() || mask.at<uint8_t>(y, x)))
        levels.at<uint8_t>(y, x) = cv::saturate_cast<uint8_t>((z - nearest) / step);
    }
  // The sensor's speckle would make edges of its own.
  cv::medianBlur(levels, levels, 3);
  return levels;
}

/// The chains of a one-pixel skeleton between its nodes (ends and branch pixels), each pixel in
/// one chain; a loop without a node is one chain from an arbitrary pixel round to it.
std::vector<std::vector<cv::Point>> walk_chains(const cv::Mat& skeleton, const cv::Mat& node) {
  cv::Mat used = cv::Mat::zeros(skeleton.size(), CV_8U);
  std::vector<std::vector<cv::Point>> chains;
  const auto follow = [&](cv::Point start, cv::Point first) {
    std::vector<cv::Point> chain{start, first};
    cv::Point prev = start, cur = first;
    while (!on(node, cur)) {
      used.at<uint8_t>(cur) = 1;
      bool moved = false;
      for (const cv::Point& d : kAround) {
        const cv::Point next = cur + d;
        if (next == prev || !on(skeleton, next)) continue;
        if (on(used, next) && !on(node, next)) continue;
        prev = cur;
        cur = next;
        chain.push_back(cur);
        moved = true;
        break;
      }
      if (!moved) break;
    }
    return chain;
  };
  for (int y = 0; y < skeleton.rows; ++y)
    for (int x = 0; x < skeleton.cols; ++x) {
      const cv::Point p(x, y);
      if (!on(node, p)) continue;
      for (const cv::Point& d : kAround) {
        const cv::Point q = p + d;
        if (!on(skeleton, q) || on(used, q)) continue;
        if (on(node, q)) {  // two nodes side by side: a chain of two pixels, once
          if (q.y > p.y || (q.y == p.y && q.x > p.x)) chains.push_back({p, q});
          continue;
        }
        chains.push_back(follow(p, q));
      }
    }
  for (int y = 0; y < skeleton.rows; ++y)
    for (int x = 0; x < skeleton.cols; ++x) {
      const cv::Point p(x, y);
      if (!on(skeleton, p) || on(used, p) || on(node, p)) continue;
      used.at<uint8_t>(p) = 1;  // a loop: start anywhere
      for (const cv::Point& d : kAround)
        if (on(skeleton, p + d) && !on(used, p + d)) {
          auto chain = follow(p, p + d);
          chains.push_back(std::move(chain));
          break;
        }
    }
  return chains;
}

void simplify(DepthEdge& e, const DepthEdgeSettings& s) {
  cv::approxPolyDP(e.pixels, e.coarse, s.coarse_px, false);
  // The fine representation: each coarse segment's own pixels simplified within it.
  size_t from = 0;
  e.fine.clear();
  for (size_t k = 1; k < e.coarse.size(); ++k) {
    size_t to = from;
    while (to < e.pixels.size() && e.pixels[to] != e.coarse[k]) ++to;
    if (to == e.pixels.size()) break;
    std::vector<cv::Point> part(e.pixels.begin() + static_cast<long>(from), e.pixels.begin() + static_cast<long>(to) + 1);
    std::vector<cv::Point> simple;
    cv::approxPolyDP(part, simple, s.fine_px, false);
    e.fine.insert(e.fine.end(), simple.begin() + (e.fine.empty() ? 0 : 1), simple.end());
    from = to;
  }
  if (e.fine.empty()) e.fine = e.coarse;
}

DepthEdge make_edge(std::vector<cv::Point> pixels, const DepthEdgeSettings& s) {
  DepthEdge e;
  e.pixels = std::move(pixels);
  simplify(e, s);
  return e;
}

}  // namespace

cv::Point2f DepthEdge::heading(int end) const {
  if (coarse.size() < 2) return {0, 0};
  const cv::Point2f a = end == 0 ? coarse[0] : coarse.back();
  const cv::Point2f b = end == 0 ? coarse[1] : coarse[coarse.size() - 2];
  const cv::Point2f d = b - a;
  const float n = std::hypot(d.x, d.y);
  return n > 0 ? d / n : cv::Point2f{0, 0};
}

DepthEdges find_depth_edges(const DepthImage& depth, const cv::Mat& mask, const DepthEdgeSettings& s) {
  DepthEdges out;
  const cv::Mat levels = depth_levels(depth, mask, s.depth_step_m);
  // Sobel's 3x3 gain: a step of h grey levels gives a gradient of 4 h.
  const double per_level = 4.0 / s.depth_step_m;
  cv::Canny(levels, out.edge_map, s.continue_step_m * per_level, s.edge_step_m * per_level, 3, true);
  cv::Mat skeleton;
  cv::ximgproc::thinning(out.edge_map, skeleton, cv::ximgproc::THINNING_GUOHALL);

  // Nodes: ends (one neighbour) and branch pixels (three or more).
  cv::Mat node = cv::Mat::zeros(skeleton.size(), CV_8U);
  std::vector<cv::Point> branches;
  for (int y = 0; y < skeleton.rows; ++y)
    for (int x = 0; x < skeleton.cols; ++x) {
      if (!skeleton.at<uint8_t>(y, x)) continue;
      const int n = neighbours(skeleton, {x, y});
      if (n == 1 || n >= 3) node.at<uint8_t>(y, x) = 1;
      if (n >= 3) branches.push_back({x, y});
    }
  for (auto& chain : walk_chains(skeleton, node)) out.edges.push_back(make_edge(std::move(chain), s));

  // Junctions where chains meet: branch pixels grouped, each chain end that lies on the group.
  std::vector<int> group(branches.size(), -1);
  std::vector<cv::Point2f> centres;
  for (size_t i = 0; i < branches.size(); ++i) {
    if (group[i] >= 0) continue;
    group[i] = static_cast<int>(centres.size());
    cv::Point2f sum = branches[i];
    int n = 1;
    for (size_t j = i + 1; j < branches.size(); ++j)
      if (group[j] < 0 && cv::norm(branches[j] - branches[i]) <= s.junction_px) {
        group[j] = group[i];
        sum += cv::Point2f(branches[j]);
        ++n;
      }
    centres.push_back(sum / n);
  }
  for (const cv::Point2f& c : centres) {
    DepthJunction j;
    j.at = c;
    for (size_t e = 0; e < out.edges.size(); ++e)
      for (int end = 0; end < 2; ++end) {
        const cv::Point p = end == 0 ? out.edges[e].pixels.front() : out.edges[e].pixels.back();
        if (cv::norm(cv::Point2f(p) - c) <= s.junction_px + 1) {
          j.edges.push_back(static_cast<int>(e));
          j.ends.push_back(end);
        }
      }
    if (j.edges.size() >= 2) out.junctions.push_back(std::move(j));
  }

  // Gaps: an open end (on no junction) of an edge long enough to trust looks up to gap_m
  // ahead for another edge; the edge it finds is split there, a three-edge junction.
  const auto at_junction = [&](cv::Point p) {
    for (const auto& j : out.junctions)
      if (cv::norm(cv::Point2f(p) - j.at) <= s.junction_px + 1) return true;
    return false;
  };
  const size_t original = out.edges.size();
  for (size_t e = 0; e < original; ++e)
    for (int end = 0; end < 2; ++end) {
      const DepthEdge& edge = out.edges[e];
      if (static_cast<int>(edge.pixels.size()) < s.min_edge_px) continue;
      const cv::Point tip = end == 0 ? edge.pixels.front() : edge.pixels.back();
      if (neighbours(skeleton, tip) != 1 || at_junction(tip)) continue;
      cv::Point reading;
      if (!depth.nearest_reading(tip, 3, reading)) continue;
      const float z = depth.metres.at<float>(reading);
      const double reach_px = s.gap_m * depth.fx / z;
      // The nearest pixel of another edge (not this one's own last stretch) within reach.
      double best = reach_px + 1;
      int hit_edge = -1;
      size_t hit_at = 0;
      for (size_t o = 0; o < out.edges.size(); ++o) {
        if (o == e || static_cast<int>(out.edges[o].pixels.size()) < s.min_edge_px) continue;  // specks
        const auto& px = out.edges[o].pixels;
        for (size_t k = 0; k < px.size(); ++k) {
          const double d = cv::norm(px[k] - tip);
          if (d < best) {
            best = d;
            hit_edge = static_cast<int>(o);
            hit_at = k;
          }
        }
      }
      if (hit_edge < 0 || best > reach_px) continue;
      // Met at the other edge's own end, running on the way this one runs: one edge broken by
      // Canny (or the sensor's noise), not two that meet.
      const auto& other = out.edges[hit_edge].pixels;
      const int other_end = cv::norm(other.front() - other[hit_at]) <= 2 ? 0
                            : cv::norm(other.back() - other[hit_at]) <= 2 ? 1 : -1;
      if (other_end >= 0 && edge.heading(end).dot(out.edges[hit_edge].heading(other_end)) < -0.85f) continue;
      DepthJunction j;
      j.at = out.edges[hit_edge].pixels[hit_at];
      j.closed_gap = true;
      j.edges.push_back(static_cast<int>(e));
      j.ends.push_back(end);
      auto& hit = out.edges[hit_edge].pixels;
      if (hit_at > 0 && hit_at + 1 < hit.size()) {  // met in its middle: split it in two there
        std::vector<cv::Point> tail(hit.begin() + static_cast<long>(hit_at), hit.end());
        hit.resize(hit_at + 1);
        out.edges[hit_edge] = make_edge(std::move(hit), s);
        out.edges.push_back(make_edge(std::move(tail), s));
        const int tail_index = static_cast<int>(out.edges.size()) - 1;
        for (auto& other : out.junctions)  // the far end is the tail's now
          for (size_t k = 0; k < other.edges.size(); ++k)
            if (other.edges[k] == hit_edge && other.ends[k] == 1) other.edges[k] = tail_index;
        j.edges.push_back(hit_edge);
        j.ends.push_back(1);
        j.edges.push_back(static_cast<int>(out.edges.size()) - 1);
        j.ends.push_back(0);
      } else {
        j.edges.push_back(hit_edge);
        j.ends.push_back(hit_at == 0 ? 0 : 1);
      }
      out.junctions.push_back(std::move(j));
    }
  return out;
}

}  // namespace graspflow::vision
