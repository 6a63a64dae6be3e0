// garment.landmarks: the landmarks of a garment spread on a table, by matching polygonal models
// to its contour (source 003, section 4.2; docs/garments.md), with the edge grasps at each
// (section 3.4).
//
// The foreground's outer contour is put clockwise and simplified to each model's N points
// (garment/contour.h), and each model is matched by Algorithm 1 over every shift and r, so the
// global optimum of Eq. 3 to 5 (garment/matching.h). The category is `category` when given,
// else the model of lowest cost. Every landmark is given in pixels and on the table plane:
// (pixel - the image centre) * `metres_per_px`, the scale of a bird's-eye camera at the table
// (source 003's data set: 0.09 cm per pixel; the world's top camera: 1.0 m over a table at f =
// 1000 px, 1 mm per pixel).
//
// Parameters:
//   models         string, the models file (default models/garments.yaml, from graspflow garments train)
//   category       string, the garment's category; empty: the model of lowest cost
//   metres_per_px  double, the table plane's scale in the image (default 0.0009)
//   min_area_px    double, a contour smaller than this is not a garment (default 2000)
//   grasp_bite_m, grasp_body_m, grasp_width_m, grasp_step_deg  the edge grasp's gripper (section 3.4)
//   debug_dir      string, pictures of the contour and the landmarks
#pragma once

#include "engine/stage.h"
#include "garment/model.h"
#include "stages/debug_images.h"
#include "stages/payload/foreground.h"
#include "stages/payload/garment.h"

namespace graspflow::vision {

class GarmentLandmarksStage : public Stage {
 public:
  struct Settings {
    std::string models = "models/garments.yaml";
    std::string category;
    double metres_per_px = 0.0009;
    double min_area_px = 2000;
    double grasp_bite_m = 0.02;
    double grasp_body_m = 0.08;
    double grasp_width_m = 0.03;
    double grasp_step_deg = 5;
    static void declare(SettingList<Settings>& s);
  };
  static Contract contract();
  Status open(const Params& params) override;
  Status process(FrameContext& frame) override;
  std::string report() const override;

  /// The outer contour of a mask's largest part, or nothing when that is smaller than
  /// `min_area_px` (not a garment).
  static std::vector<cv::Point2d> garment_outline(const cv::Mat& mask, double min_area_px);
  /// The landmarks of the garment whose outer contour is `outline` (px, any orientation).
  /// Exposed for tests and the evaluation.
  static Result<GarmentLandmarks> find(const std::vector<cv::Point2d>& outline, const garment::GarmentModels& models,
                                       const Settings& s, cv::Size image);

 private:
  Settings settings_;
  garment::GarmentModels models_;
  std::atomic<uint64_t> matched_{0}, too_small_{0};
  DebugImages debug_;
};

}  // namespace graspflow::vision
