// localize.plane: each 2-D corner placed in 3-D by a weighted plane fit, or rejected (source
// 000, section III-D).
//
// The points used are the confident stereo points (confidence >= min_confidence) inside the
// corner's wedge (between its two rays) within radius_px of the tip, weighted by a Gaussian of
// sigma_px centred on the tip. The plane minimises the weighted squared distances (the normal
// is the weighted covariance's smallest eigenvector). A corner is rejected, with the reason
// recorded, when the total weight is below min_weight, or when more than max_outlier_fraction
// of the weight lies over outlier_m from the plane (0.4 cm and 10 % in the paper). The tip is
// where the tip pixel's ray meets the plane; the rays are the sides' pixels carried onto it.
//
// Lengths in px are at 3312x4416 and scale with the image (stages/paper_scale.h).
#pragma once

#include "engine/stage.h"
#include "stages/debug_images.h"
#include "stages/payload/corners.h"
#include "stages/payload/image.h"
#include "stages/payload/points.h"

namespace graspflow::vision {

struct PlaneFitSettings {
  double radius_px = 300, sigma_px = 150;  ///< at the image's own resolution once scaled
  double min_confidence = 0.5;
  double min_weight = 50;
  double outlier_m = 0.004;
  double max_outlier_fraction = 0.10;
};

/// Places one corner; `accepted` and `rejected_because` say how it went.
Corner3D localize_corner(const Corner2D& corner, const PointCloud& points, const StereoRig& rig,
                         const PlaneFitSettings& settings);

class PlaneLocalize : public Stage {
 public:
  struct Settings {
    double radius_px = 300;
    double sigma_px = 150;
    double min_confidence = 0.5;
    double min_weight = 50;
    double outlier_m = 0.004;
    double max_outlier_fraction = 0.10;
    static void declare(SettingList<Settings>& s);
  };
  static Contract contract();
  Status open(const Params& params) override;
  Status process(FrameContext& frame) override;
  std::string report() const override { return debug_.report(); }

 private:
  Settings settings_;
  PlaneFitSettings at_paper_size_;
  DebugImages debug_;
};

}  // namespace graspflow::vision
