// segment.table: a garment spread on a real table, textured (wood grain) or plain, by what does
// not fit the table's own colours: no green screen (source 003, section 4.2: "segmentation of
// the garment using colour information", its data set shot on a wooden table).
//
// The table's colours are a mixture of `components` Gaussians in CIE Lab, learned by EM
// from the image's border, a band `border` of its width and height wide,
// on every frame (a garment spread for folding lies inside the view, so the border is table),
// or once from a photograph of the empty table (`table`). A pixel belongs to the garment when
// its squared Mahalanobis distance to the nearest component exceeds `threshold` (16: beyond
// 99.9 % of a Gaussian's mass in three dimensions), the image first blurred by `blur_px` against
// its noise; the mask is opened and closed, reduced to its largest part and its holes filled.
// The boundary points E_t are as every segmentation gives them.
//
// Limits, honestly: a garment of the table's colour is not told from it; a shadow strong enough
// to leave the table's colours is taken as garment; with a border learned per frame, a garment
// that reaches the border teaches the model its own colours there (the mask then misses it).
// Per frame the output carries the mask's share of the image and a confidence: the share of the
// mask's pixels well clear of the threshold (four times it).
//
// Parameters:
//   table       string, a photograph of the empty table to learn from; empty: each image's border
//   border      double, the border band's share of the image's width and height (default 0.03)
//   components  int, Gaussians in the table's colour model (default 3)
//   threshold   double, the squared Mahalanobis distance beyond which a pixel is garment (default 16)
//   morph_px    double, the opening and closing that clean the mask, px of the image (default 5)
//   blur_px     double, a Gaussian's sigma over the image before its colours are judged, px (default 1)
//   scale       double, segment at this scale of the image (default 1)
//   debug_dir   string, pictures of the distance and the mask
#pragma once

#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "engine/stage.h"
#include "stages/debug_images.h"
#include "stages/payload/foreground.h"
#include "stages/payload/image.h"
#include "stages/segment/plausibility.h"

namespace graspflow::vision {

/// The table's colours: Gaussians in Lab (L 0..100), and the squared Mahalanobis distance of a
/// colour to the nearest of them.
class TableColours {
 public:
  /// Learns from the BGR pixels of `image` where `where` is non-zero (every one if empty).
  static Result<TableColours> learn(const cv::Mat& image, const cv::Mat& where, int components);
  /// Per pixel of a BGR image, CV_32F.
  cv::Mat distance2(const cv::Mat& bgr) const;
  /// The same from an image already in Lab (CV_32FC3, L 0..100), as segment() has it.
  static Result<TableColours> learn_lab(const cv::Mat& lab, const cv::Mat& where, int components);
  cv::Mat distance2_lab(const cv::Mat& lab) const;
  int components() const { return static_cast<int>(means_.size()); }

 private:
  std::vector<cv::Vec3d> means_;
  std::vector<cv::Matx33d> inverse_;
};

class TableSegment : public Stage {
 public:
  struct Settings {
    std::string table;
    double border = 0.03;
    int64_t components = 3;
    double threshold = 16;
    double morph_px = 5;
    double blur_px = 1;
    double scale = 1;
    static void declare(SettingList<Settings>& s);
  };
  static Contract contract();
  Status open(const Params& params) override;
  Status process(FrameContext& frame) override;
  std::string report() const override { return debug_.report(); }

  /// The table's colours from a photograph of it (where `where` is non-zero, every pixel if
  /// empty), seen as segment() sees an image (the same scale and blur).
  static Result<TableColours> learn_table(const cv::Mat& photo, const cv::Mat& where, const Settings& s);
  /// The garment's mask in `bgr` (255), against `table` or, when it is null, the image's own
  /// border; `confidence` receives the share of clear pixels. Exposed for tests and benchmarks.
  static Result<cv::Mat> segment(const cv::Mat& bgr, const TableColours* table, const Settings& s,
                                 double* confidence = nullptr, cv::Mat* distance = nullptr);

 private:
  Settings settings_;
  std::optional<TableColours> table_;  // learned from `table` at open, else per frame
  MaskPlausibility plausibility_{"segment.table", 0.8};
  DebugImages debug_;
};

}  // namespace graspflow::vision
