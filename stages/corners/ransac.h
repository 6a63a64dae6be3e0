// corners.ransac: corners fitted to border points by RANSAC (source 000, section III-C and
// footnote 7).
//
// Two border points are compatible when each lies on the inside (the foreground side) of the
// other's edge line and the corner their lines form has an angle in [angle_min_deg,
// angle_max_deg]. Each of `iterations` attempts samples a compatible pair; the lines' crossing is
// the tip and the rays run from it through the two points. Points within d_inlier_px of a ray
// are its inliers; a side's length runs from the tip until the gaps between the inliers
// projected onto the ray add up to l_gap_px; the corner's size is the shorter side. The largest
// corner of size at least l_min_px wins, its sides are refitted to their inliers by least
// squares, its inliers are removed, and the search repeats for up to `max_corners` corners with
// disjoint inlier sets. A corner whose tip lies outside the image is not one: its sides run out
// of the picture and the tip is only extrapolated. Seeded, so a run repeats exactly.
//
// Lengths in px are at 3312x4416 and scale with the image (stages/paper_scale.h). The output
// carries nothing when no corner is found, so the stereo stages after it are skipped for the
// frame (footnote 4).
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "engine/stage.h"
#include "stages/debug_images.h"
#include "stages/payload/border.h"
#include "stages/payload/corners.h"

namespace graspflow::vision {

struct CornerSearch {
  double d_inlier_px = 25;  ///< at the image's own resolution once scaled
  double l_gap_px = 45;
  double l_min_px = 300;
  double angle_min_deg = 45, angle_max_deg = 110;
  int iterations = 2000;
  int max_corners = 4;
  cv::Size image;  ///< tips outside it are not corners; empty: no bound
  static void declare(SettingList<CornerSearch>& s);
};

/// The corners of section III-C among `points`, largest first; `seed` fixes the sampling.
Corners2D fit_corners(const std::vector<EdgePoint>& points, const CornerSearch& search, uint64_t seed);

class RansacCorners : public Stage {
 public:
  static constexpr const char* kType = "corners.ransac";
  /// The parameters; lengths in px at 3312x4416 (paper_scale.h).
  struct Settings {
    CornerSearch search;  ///< `image` unset
    int64_t seed = 1;
    double grip_radius_px = 0;
    static void declare(SettingList<Settings>& s);
    /// The search at `image`'s resolution, bounded by it (what process() and graspflow eval run).
    CornerSearch search_at(cv::Size image) const;
    /// The grip radius at `image`'s resolution.
    double grip_radius_at(cv::Size image) const;
    /// The sampling's seed for a frame: parallel frames stay independent, every run repeats.
    uint64_t sample_seed(uint64_t frame_seq) const {
      return static_cast<uint64_t>(seed) * 0x9e3779b97f4a7c15ull + frame_seq;
    }
  };
  static Contract contract();
  Status open(const Params& params) override;
  Status process(FrameContext& frame) override;
  std::string report() const override { return debug_.report(); }

 private:
  Settings settings_;
  DebugImages debug_;
};

}  // namespace graspflow::vision
