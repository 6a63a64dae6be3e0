#include "stages/garment/landmarks.h"

#include <algorithm>
#include <cmath>
#include <map>

#include <opencv2/imgproc.hpp>

#include "engine/registry.h"
#include "garment/contour.h"
#include "garment/edge_grasp.h"
#include "garment/matching.h"

namespace graspflow::vision {

Contract GarmentLandmarksStage::contract() {
  Contract c("garment.landmarks",
             "A spread garment's landmarks by polygonal models matched to its contour, with edge grasps at each");
  c.implements("source 003, section 4.2 (polygonal models, Eq. 3-5, Algorithm 1) and section 3.4 (edge grasps)");
  c.input<Foreground>("foreground", "the garment's mask, from above (segment.table)");
  c.output<GarmentLandmarks>("landmarks", "category, cost, landmarks in px and on the table; nothing when no garment");
  c.settings<Settings>();
  DebugImages::declare(c);
  return c;
}

void GarmentLandmarksStage::Settings::declare(SettingList<Settings>& s) {
  s.add(&Settings::models, "models", "", "the models file, from graspflow garments train");
  s.add(&Settings::category, "category", "", "the garment's category; empty: the model of lowest cost");
  s.add(&Settings::metres_per_px, "metres_per_px", "m/px", "the table plane's scale in the image").range(1e-6, 1);
  s.add(&Settings::min_area_px, "min_area_px", "px^2", "a contour smaller than this is not a garment").at_least(0);
  s.add(&Settings::grasp_bite_m, "grasp_bite_m", "m", "how far the jaws reach into the garment").range(0.001, 0.5);
  s.add(&Settings::grasp_body_m, "grasp_body_m", "m", "the gripper's body behind the point, off the garment")
      .range(0.001, 1);
  s.add(&Settings::grasp_width_m, "grasp_width_m", "m", "the gripper's body's width").range(0.001, 0.5);
  s.add(&Settings::grasp_step_deg, "grasp_step_deg", "deg", "the rotations sampled about the table's normal")
      .range(0.5, 90);
}

Status GarmentLandmarksStage::open(const Params& p) {
  settings_ = read_settings<Settings>(p);
  auto models = garment::GarmentModels::read(settings_.models);
  if (!models) return models.status();
  models_ = std::move(*models);
  if (!settings_.category.empty() && !models_.find(settings_.category)) {
    auto known = garment::topology(settings_.category);
    return Status::error(known ? settings_.models + ": has no " + settings_.category + " model" : known.message());
  }
  return debug_.open(p);
}

Result<GarmentLandmarks> GarmentLandmarksStage::find(const std::vector<cv::Point2d>& outline,
                                                     const garment::GarmentModels& models, const Settings& s,
                                                     cv::Size image) {
  const std::vector<cv::Point2d> contour = garment::clockwise(outline);
  GarmentLandmarks out;
  out.cost = 1e300;
  std::vector<cv::Point2d> best_points;
  std::map<int, std::vector<cv::Point2d>> simplified;  // by N: the two shirts share theirs
  for (const garment::GarmentModel& model : models.all()) {
    if (!s.category.empty() && model.category() != s.category) continue;
    const int n = model.topology().contour_points;
    if (!simplified.count(n)) simplified[n] = garment::simplify(contour, n);
    const std::vector<cv::Point2d>& simple = simplified[n];
    const garment::MatchResult r = garment::match(model, simple);
    if (!r.found) continue;
    out.costs.emplace_back(model.category(), r.cost);
    if (r.cost < out.cost) {
      out.cost = r.cost;
      out.category = model.category();
      out.contour = simple;
      best_points = {};
      for (int i : r.points) best_points.push_back(simple[i]);
    }
  }
  if (out.category.empty()) return Status::error("the contour has fewer points than every model has vertices");
  std::sort(out.costs.begin(), out.costs.end(), [](const auto& a, const auto& b) { return a.second < b.second; });
  const garment::GarmentModel& model = *models.find(out.category);
  const cv::Point2d centre(image.width / 2.0, image.height / 2.0);
  garment::EdgeGraspSettings grasp;
  grasp.bite = s.grasp_bite_m / s.metres_per_px;
  grasp.body_length = s.grasp_body_m / s.metres_per_px;
  grasp.body_width = s.grasp_width_m / s.metres_per_px;
  grasp.step_deg = s.grasp_step_deg;
  for (size_t m = 0; m < best_points.size(); ++m) {
    GarmentLandmark l;
    l.name = model.vertex_name(static_cast<int>(m));
    l.pixel = best_points[m];
    l.table_m = (best_points[m] - centre) * s.metres_per_px;
    for (const garment::EdgeGrasp& g : garment::edge_grasps(contour, best_points[m], grasp))
      l.grasp_approaches.push_back(g.approach_rad);
    out.landmarks.push_back(std::move(l));
  }
  return out;
}

std::vector<cv::Point2d> GarmentLandmarksStage::garment_outline(const cv::Mat& mask, double min_area_px) {
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  const auto largest = std::max_element(contours.begin(), contours.end(), [](const auto& a, const auto& b) {
    return cv::contourArea(a) < cv::contourArea(b);
  });
  if (largest == contours.end() || cv::contourArea(*largest) < min_area_px) return {};
  return {largest->begin(), largest->end()};
}

Status GarmentLandmarksStage::process(FrameContext& frame) {
  const Foreground& fg = frame.in<Foreground>("foreground");
  const std::vector<cv::Point2d> outline = garment_outline(fg.mask, settings_.min_area_px);
  if (outline.empty()) {
    ++too_small_;
    return Status::ok();
  }
  auto found = find(outline, models_, settings_, fg.mask.size());
  if (!found) return Status::error("frame " + std::to_string(frame.seq()) + ": " + found.message());
  ++matched_;
  if (debug_.enabled()) {
    cv::Mat picture;
    cv::cvtColor(fg.mask, picture, cv::COLOR_GRAY2BGR);
    picture *= 0.35;
    std::vector<cv::Point> poly;
    for (const cv::Point2d& p : found->contour) poly.emplace_back(cv::Point(p));
    cv::polylines(picture, poly, true, cv::Scalar(255, 200, 0), 2, cv::LINE_AA);
    for (const GarmentLandmark& l : found->landmarks) {
      cv::circle(picture, l.pixel, 9, cv::Scalar(0, 0, 255), cv::FILLED, cv::LINE_AA);
      if (!l.grasp_approaches.empty()) {
        const double a = l.grasp_approaches.front();
        const cv::Point2d from = l.pixel - 60 * cv::Point2d(std::cos(a), std::sin(a));
        cv::arrowedLine(picture, from, l.pixel, cv::Scalar(0, 255, 0), 2, cv::LINE_AA, 0, 0.25);
      }
      cv::putText(picture, l.name, l.pixel + cv::Point2d(12, -8), cv::FONT_HERSHEY_SIMPLEX, 0.7,
                  cv::Scalar(255, 255, 255), 2, cv::LINE_AA);
    }
    cv::putText(picture, found->category, {20, 40}, cv::FONT_HERSHEY_SIMPLEX, 1.2, cv::Scalar(255, 255, 255), 2,
                cv::LINE_AA);
    debug_.png("landmarks", frame.seq(), picture);
  }
  frame.out("landmarks", std::move(*found));
  return Status::ok();
}

std::string GarmentLandmarksStage::report() const {
  std::string out = "matched " + std::to_string(matched_.load()) + " garments";
  if (too_small_ > 0) out += ", " + std::to_string(too_small_.load()) + " masks too small to be one";
  const std::string pictures = debug_.report();
  return pictures.empty() ? out : out + "; " + pictures;
}

}  // namespace graspflow::vision

GRASPFLOW_REGISTER_STAGE(graspflow::vision::GarmentLandmarksStage)
