#include "stages/grasp/lowest_point.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "engine/registry.h"
#include "stages/opencv_threads.h"
#include "stages/segment/depth_cone.h"

namespace graspflow::vision {

namespace {

/// Comma-separated numbers, or why not.
Result<std::vector<double>> numbers(const std::string& text, const std::string& name) {
  std::vector<double> out;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    size_t used = 0;
    try {
      out.push_back(std::stod(item, &used));
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || item.find_first_not_of(" \t", used) != std::string::npos)
      return Status::error("parameter '" + name + "': '" + item + "' is not a number");
  }
  return out;
}

}  // namespace

Contract LowestPointGrasp::contract() {
  Contract c("grasp.lowest_point", "A grasp at the lowest point of a hanging garment, oriented by a plane fit");
  c.implements("source 003, section 3.3.1 (lowest point, mean shift, plane of least squared error)");
  c.input<DepthImage>("depth", "the depth image the mask was cut from");
  c.input<Foreground>("foreground", "the cloth: segment.depth_cone's mask");
  c.output<GraspCandidates>("grasps", "one grasp, camera frame; its rejected_because says so when outside workspace_m");
  c.settings<Settings>();
  DebugImages::declare(c);  // the grasp over the cloth's depth
  return c;
}

void LowestPointGrasp::Settings::declare(SettingList<Settings>& s) {
  s.add(&Settings::down, "down", "", "the robot's vertical in the camera's frame, \"x,y,z\"");
  s.add(&Settings::shift_radius_m, "shift_radius_m", "m", "the mean-shift radius around the lowest point").range(0.001, 1);
  s.add(&Settings::grasp_above_m, "grasp_above_m", "m", "the grasp's height above the lowest point").range(0, 0.5);
  s.add(&Settings::plane_radii_m, "plane_radii_m", "m", "the neighbourhoods planes are fitted to, comma-separated");
  s.add(&Settings::from, "from", "", "the side the grasping gripper comes from: left or right");
  s.add(&Settings::workspace_m, "workspace_m", "m", "\"x0,x1,y0,y1,z0,z1\" in the camera's frame; empty: no check");
  s.rule([](const Settings& v) { return parse_direction(v.down, "down").status(); });
  s.rule([](const Settings& v) { return numbers(v.plane_radii_m, "plane_radii_m").status(); });
  s.rule([](const Settings& v) {
    return v.from == "left" || v.from == "right" ? Status::ok()
                                                 : Status::error("parameter 'from': '" + v.from + "' is not left or right");
  });
  s.rule([](const Settings& v) {
    if (v.workspace_m.empty()) return Status::ok();
    auto w = numbers(v.workspace_m, "workspace_m");
    if (!w) return w.status();
    if (w->size() != 6 || (*w)[0] > (*w)[1] || (*w)[2] > (*w)[3] || (*w)[4] > (*w)[5])
      return Status::error("parameter 'workspace_m': expected six numbers x0,x1,y0,y1,z0,z1 with each low bound first");
    return Status::ok();
  });
}

Status LowestPointGrasp::open(const Params& p) {
  settings_ = read_settings<Settings>(p);
  use_engine_threads_only();
  // The rules ran when the graph loaded; a stage opened on its own (a test, a tool) runs them here.
  if (Status s = settings_of<Settings>().check(settings_); !s.is_ok()) return s;
  down_ = *parse_direction(settings_.down, "down");
  radii_ = *numbers(settings_.plane_radii_m, "plane_radii_m");
  workspace_ = settings_.workspace_m.empty() ? std::vector<double>{} : *numbers(settings_.workspace_m, "workspace_m");
  return debug_.open(p);
}

std::optional<LowestPointGrasp::Found> LowestPointGrasp::find(const std::vector<cv::Vec3f>& cloth, cv::Vec3f down,
                                                              double shift_radius_m, double grasp_above_m,
                                                              const std::vector<double>& plane_radii_m, bool from_left) {
  if (cloth.empty()) return std::nullopt;
  Found found;
  // The lowest point with cloth around it: a lone reading below the cloth (a speck the cone let
  // in) is not the garment's lowest point. Around means across the view (x and y): a cloth seen
  // edge-on spreads its hem along the line of sight, where no two readings are near in 3-D.
  constexpr float kSupport = 0.01f;
  constexpr int kSupportPoints = 10;
  std::vector<std::pair<float, int>> by_height;
  by_height.reserve(cloth.size());
  for (size_t i = 0; i < cloth.size(); ++i) by_height.emplace_back(-cloth[i].dot(down), static_cast<int>(i));
  std::sort(by_height.begin(), by_height.end());  // lowest first
  bool supported = false;
  for (size_t i = 0; i < by_height.size() && !supported; ++i) {
    const cv::Vec3f& c = cloth[by_height[i].second];
    int around = 0;
    for (size_t j = 0; j < by_height.size() && by_height[j].first <= by_height[i].first + kSupport; ++j)
      if (by_height[j].first >= by_height[i].first - kSupport) {
        const cv::Vec3f d = cloth[by_height[j].second] - c;
        if (d[0] * d[0] + d[1] * d[1] <= kSupport * kSupport) ++around;
      }
    if (around >= kSupportPoints) {
      found.lowest = c;
      supported = true;
    }
  }
  if (!supported) return std::nullopt;
  auto near = [&](const cv::Vec3f& c, double r) {
    std::vector<cv::Vec3f> out;
    for (const cv::Vec3f& q : cloth)
      if (cv::norm(q - c) <= r) out.push_back(q);
    return out;
  };
  // One mean-shift step: off a single noisy pixel, onto the cloth around it.
  const std::vector<cv::Vec3f> shifted = near(found.lowest, shift_radius_m);
  cv::Vec3f g(0, 0, 0);
  for (const cv::Vec3f& q : shifted) g += q;
  g *= 1.f / static_cast<float>(shifted.size());
  // Across, the mean; down, `grasp_above_m` above the lowest point: the mean of a neighbourhood
  // lies well above the hem where the cloth is seen edge-on, and the fingers are to take the hem.
  g += (found.lowest.dot(down) - static_cast<float>(grasp_above_m) - g.dot(down)) * down;

  // The plane of least mean squared residual among the neighbourhoods.
  bool fitted = false;
  cv::Vec3f normal;
  for (double r : plane_radii_m) {
    const std::vector<cv::Vec3f> pts = near(g, r);
    if (pts.size() < 20) continue;
    cv::Mat data(static_cast<int>(pts.size()), 3, CV_32F);
    for (size_t i = 0; i < pts.size(); ++i)
      for (int k = 0; k < 3; ++k) data.at<float>(static_cast<int>(i), k) = pts[i][k];
    cv::PCA pca(data, cv::Mat(), cv::PCA::DATA_AS_ROW);
    const double mse = pca.eigenvalues.at<float>(2);  // the mean squared distance to the plane
    if (!fitted || mse < found.plane_mse_m2) {
      fitted = true;
      found.plane_mse_m2 = mse;
      found.plane_radius_m = r;
      normal = cv::Vec3f(pca.eigenvectors.at<float>(2, 0), pca.eigenvectors.at<float>(2, 1),
                         pca.eigenvectors.at<float>(2, 2));
    }
  }
  if (!fitted) return std::nullopt;
  if (normal[2] > 0) normal = -normal;  // facing the camera
  // Perpendicular to the normal and to the vertical: sideways, in the cloth's plane. A normal
  // along the vertical (a cloth end lying level) leaves the camera's x as that direction.
  cv::Vec3f approach = normal.cross(down);
  if (cv::norm(approach) < 0.2) approach = cv::Vec3f(1, 0, 0) - normal * normal[0];
  approach *= 1.f / static_cast<float>(cv::norm(approach));
  if ((approach[0] < 0) == from_left) approach = -approach;  // from the left: moving towards +x
  GraspCandidate& grasp = found.grasp;
  grasp.position = cv::Vec3d(g[0], g[1], g[2]);
  grasp.approach = cv::Vec3d(approach[0], approach[1], approach[2]);
  grasp.closing = cv::Vec3d(normal[0], normal[1], normal[2]);
  grasp.score = 1.0 / (1.0 + found.plane_mse_m2 * 1e6);  // 1 for a perfect plane, 0.5 at 1 mm rms
  return found;
}

Status LowestPointGrasp::process(FrameContext& frame) {
  const DepthImage& depth = frame.in<DepthImage>("depth");
  const Foreground& fg = frame.in<Foreground>("foreground");
  if (fg.mask.size() != depth.metres.size())
    return Status::error("the mask is " + std::to_string(fg.mask.cols) + "x" + std::to_string(fg.mask.rows) +
                         ", the depth image " + std::to_string(depth.metres.cols) + "x" +
                         std::to_string(depth.metres.rows));
  std::vector<cv::Vec3f> cloth;
  for (int y = fg.box.y; y < fg.box.y + fg.box.height; ++y)
    for (int x = fg.box.x; x < fg.box.x + fg.box.width; ++x)
      if (fg.mask.at<uchar>(y, x) && depth.has(x, y)) cloth.push_back(depth.point(x, y));
  auto found = find(cloth, down_, settings_.shift_radius_m, settings_.grasp_above_m, radii_, settings_.from == "left");
  if (!found) return Status::ok();  // too few points for a plane: nothing to grasp
  GraspCandidate grasp = found->grasp;
  if (!workspace_.empty()) {
    // Not `checked`: that is grasp.filter's word, with the pose in an arm's base frame.
    static const char* axis[] = {"x", "y", "z"};
    for (int k = 0; k < 3 && grasp.rejected_because.empty(); ++k) {
      const double v = grasp.position[k], lo = workspace_[2 * k], hi = workspace_[2 * k + 1];
      if (v < lo || v > hi) {
        char why[160];
        std::snprintf(why, sizeof why, "outside the workspace: %s %.3f m %s %.3f: turn the garment", axis[k], v,
                      v < lo ? "<" : ">", v < lo ? lo : hi);
        grasp.rejected_because = why;
      }
    }
  }
  if (debug_.enabled()) {
    // The cloth's depth (nearest hot), the lowest point and the grasp: where, and the way in.
    cv::Mat near_first = cv::Mat::zeros(depth.metres.size(), CV_32F);
    cv::subtract(cv::Scalar(3.0), depth.metres, near_first, fg.mask);
    cv::Mat shown = DebugImages::heat_map(near_first, 3.0f);
    const auto pixel = [&](const cv::Vec3d& p) {
      return cv::Point2d(depth.fx * p[0] / p[2] + depth.cx, depth.fy * p[1] / p[2] + depth.cy);
    };
    const cv::Vec3d lowest(found->lowest[0], found->lowest[1], found->lowest[2]);
    cv::circle(shown, pixel(lowest), 5, {255, 255, 0}, 2);
    const cv::Scalar colour = grasp.rejected_because.empty() ? cv::Scalar(0, 255, 0) : cv::Scalar(255, 0, 255);
    cv::drawMarker(shown, pixel(grasp.position), colour, cv::MARKER_CROSS, 16, 2);
    cv::arrowedLine(shown, pixel(grasp.position - 0.08 * grasp.approach), pixel(grasp.position), colour, 2);
    debug_.png("lowest", frame.seq(), shown);
  }
  frame.out("grasps", GraspCandidates{grasp});
  return Status::ok();
}

}  // namespace graspflow::vision

GRASPFLOW_REGISTER_STAGE(graspflow::vision::LowestPointGrasp)
