#include "stages/grasp/outline.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "engine/registry.h"
#include "stages/grasp/graspability.h"
#include "stages/opencv_threads.h"
#include "stages/payload/image.h"

namespace graspflow::vision {

namespace {

/// The cloth nearest the camera within 3 px of `p`, as a point; false where there is none.
bool point_near(const DepthImage& d, cv::Point p, cv::Vec3d& out) {
  cv::Point at;
  if (!d.nearest_reading(p, 3, at)) return false;
  const cv::Vec3f v = d.point(at.x, at.y);
  out = {v[0], v[1], v[2]};
  return true;
}

/// The 3-D direction of the image segment a -> b on the cloth, unit; the image's own direction
/// at the depth of `a` where b has no reading.
cv::Vec3d direction_3d(const DepthImage& d, cv::Point a, cv::Point b) {
  cv::Vec3d pa, pb;
  if (point_near(d, a, pa) && point_near(d, b, pb) && cv::norm(pb - pa) > 1e-4) return cv::normalize(pb - pa);
  const cv::Vec3d flat(b.x - a.x, b.y - a.y, 0);
  return cv::norm(flat) > 0 ? cv::normalize(flat) : cv::Vec3d(1, 0, 0);
}

}  // namespace

Contract OutlineGrasp::contract() {
  Contract c("grasp.outline", "Grasps at the outline points of a hanging garment: folds and near-horizontal edges, checked for graspability");
  c.implements("source 003, section 4.3 (edges and junctions, outline points, graspability)");
  c.input<DepthImage>("depth", "the depth image the mask was cut from");
  c.input<Foreground>("foreground", "the cloth: segment.depth_cone's mask");
  c.optional_input<FrameInfo>("info", "where the robot holds the cloth (grips, px): no candidate near it");
  c.output<GraspCandidates>("grasps", "every candidate checked, camera frame; the first feasible one is the grasp");
  c.settings<Settings>();
  DebugImages::declare(c);
  return c;
}

void OutlineGrasp::Settings::declare(SettingList<Settings>& s) {
  s.add(&Settings::edge_step_m, "edge_step_m", "m", "a jump in depth that starts an edge (Canny's high threshold; half of it carries one on)")
      .range(0.001, 1);
  s.add(&Settings::gap_m, "gap_m", "m", "an open edge end looks this far for another edge (source 003: 2 cm)").range(0, 0.2);
  s.add(&Settings::fold_offset_px, "fold_offset_px", "px", "a fold's candidate, this far from its junction along its lowest edge")
      .range(0, 100);
  s.add(&Settings::horizontal, "horizontal", "", "near-horizontal edges are outline points too");
  s.add(&Settings::max_candidates, "max_candidates", "", "candidates checked per frame at most (each about 0.2 s on one core)")
      .range(1, 64);
  s.add(&Settings::grip_clear_px, "grip_clear_px", "px", "no candidate this near a grip of `info`").range(0, 10000);
  s.add(&Settings::crease_m, "crease_m", "m",
        "a horizontal edge whose front layer recedes more than this towards it is a crease, not a hem; 0: keep all")
      .range(0, 1);
  s.add(&Settings::step_deg, "step_deg", "deg", "the exhaustive test's step per rotation axis (source 003: 18)").range(1, 90);
}

Status OutlineGrasp::open(const Params& p) {
  settings_ = read_settings<Settings>(p);
  use_engine_threads_only();
  return debug_.open(p);
}

OutlineView find_outline(const DepthImage& depth, const cv::Mat& mask, const FrameInfo* info,
                         const OutlineGrasp::Settings& settings) {
  DepthEdgeSettings edge_settings;
  edge_settings.edge_step_m = settings.edge_step_m;
  edge_settings.continue_step_m = settings.edge_step_m / 2;
  edge_settings.gap_m = settings.gap_m;
  OutlineView out;
  out.edges = find_depth_edges(depth, mask, edge_settings);
  const OutlineSettings outline;
  out.verdicts = judge_folds(depth, out.edges, outline);

  // Folds first, the one nearest the grip (the highest) first; then horizontal edges, longest first.
  std::vector<OutlineCandidate> folds;
  for (const FoldVerdict& v : out.verdicts) {
    if (!v.is_fold()) continue;
    const DepthJunction& j = out.edges.junctions[v.junction];
    const DepthEdge& e3 = out.edges.edges[v.e3];
    int end = 0;
    for (size_t k = 0; k < j.edges.size(); ++k)
      if (j.edges[k] == v.e3) end = j.ends[k];
    OutlineCandidate c;
    c.fold = true;
    c.junction = j.at;
    c.pixel = j.at + e3.heading(end) * static_cast<float>(settings.fold_offset_px);
    if (!point_near(depth, c.pixel, c.point)) continue;
    c.along = direction_3d(depth, j.at, c.pixel);
    folds.push_back(c);
  }
  std::stable_sort(folds.begin(), folds.end(),
                   [](const OutlineCandidate& a, const OutlineCandidate& b) { return a.junction.y < b.junction.y; });
  out.candidates = std::move(folds);
  if (settings.horizontal) {
    std::vector<OutlineCandidate> level;
    for (const HorizontalEdge& h : horizontal_edges(out.edges, outline)) {
      OutlineCandidate c;
      c.pixel = (h.a + h.b) / 2;
      if (!point_near(depth, c.pixel, c.point)) continue;
      c.along = direction_3d(depth, h.a, h.b);
      const cv::Point d = h.b - h.a;
      c.length_px = std::hypot(d.x, d.y);
      c.rounding_m = edge_rounding_m(depth, h.a, h.b);
      if (settings.crease_m > 0 && !(c.rounding_m <= settings.crease_m)) continue;  // a crease, or not told
      level.push_back(c);
    }
    std::stable_sort(level.begin(), level.end(),
                     [](const OutlineCandidate& a, const OutlineCandidate& b) { return a.length_px > b.length_px; });
    out.candidates.insert(out.candidates.end(), level.begin(), level.end());
  }
  if (info)
    out.candidates.erase(std::remove_if(out.candidates.begin(), out.candidates.end(),
                                        [&](const OutlineCandidate& c) { return info->near_grip(c.pixel, settings.grip_clear_px); }),
                         out.candidates.end());
  return out;
}

std::vector<cv::Vec3f> masked_cloud(const DepthImage& depth, const cv::Mat& mask) {
  std::vector<cv::Vec3f> cloud;
  for (int y = 0; y < depth.metres.rows; ++y)
    for (int x = 0; x < depth.metres.cols; ++x)
      if (mask.at<uint8_t>(y, x) && depth.has(x, y)) cloud.push_back(depth.point(x, y));
  return cloud;
}

GraspCandidate check_candidate(const Graspability& graspability, const VirtualGripper& gripper,
                               const OutlineCandidate& c, double step_deg) {
  GraspCandidate g;
  g.position = c.point;
  const auto best = graspability.check(gripper, c.point, c.along, 0.01, step_deg);
  if (best) {
    g.feasible = true;
    g.position = best->point;
    for (int k = 0; k < 3; ++k) {  // the gripper's axes: approach, closing (graspability.h)
      g.approach[k] = best->rotation(k, 0);
      g.closing[k] = best->rotation(k, 1);
    }
    g.score = 1 - best->cost;
    g.opening_m = gripper.gap_m;
    return g;
  }
  const cv::Vec3f point(static_cast<float>(c.point[0]), static_cast<float>(c.point[1]), static_cast<float>(c.point[2]));
  const bool room_behind = graspability.no_layer_behind(point, cv::normalize(point));
  g.rejected_because = std::string(c.what()) + ": no collision-free orientation of the gripper" +
                       (room_behind ? "" : " (a layer within 3 cm behind)");
  return g;
}

Status OutlineGrasp::process(FrameContext& frame) {
  const DepthImage& depth = frame.in<DepthImage>("depth");
  const Foreground& cloth = frame.in<Foreground>("foreground");
  if (cloth.mask.empty() || cloth.mask.size() != depth.metres.size())
    return Status::error("the foreground's mask is not the depth image's size");
  OutlineView view = find_outline(depth, cloth.mask, frame.in_optional<FrameInfo>("info"), settings_);
  std::vector<OutlineCandidate>& candidates = view.candidates;
  if (static_cast<int>(candidates.size()) > settings_.max_candidates) candidates.resize(settings_.max_candidates);

  GraspCandidates out;
  if (!candidates.empty()) {
    const Graspability graspability(masked_cloud(depth, cloth.mask));
    const VirtualGripper gripper;
    for (const OutlineCandidate& c : candidates) out.push_back(check_candidate(graspability, gripper, c, settings_.step_deg));
  }
  if (debug_.enabled()) {
    cv::Mat shown;
    cv::cvtColor(cloth.mask / 2, shown, cv::COLOR_GRAY2BGR);
    for (const auto& e : view.edges.edges) cv::polylines(shown, e.fine, false, {0, 200, 255}, 1);
    for (const auto& j : view.edges.junctions) cv::circle(shown, j.at, 3, {0, 255, 0}, 1);
    for (const auto& v : view.verdicts)
      if (v.is_fold()) cv::circle(shown, view.edges.junctions[v.junction].at, 6, {0, 0, 255}, 2);
    for (size_t k = 0; k < candidates.size(); ++k)
      cv::drawMarker(shown, candidates[k].pixel, out[k].feasible ? cv::Scalar(0, 255, 0) : cv::Scalar(255, 0, 255),
                     cv::MARKER_CROSS, 12, 2);
    debug_.png("outline", frame.seq(), shown);
  }
  if (!out.empty()) frame.out("grasps", std::move(out));
  return Status::ok();
}

}  // namespace graspflow::vision

GRASPFLOW_REGISTER_STAGE(graspflow::vision::OutlineGrasp)
