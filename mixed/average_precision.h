// Average precision of rotated-box detections against a pile's truth, as source 004's Table 1
// reports it: AP, the mean over the overlap thresholds 0.50, 0.55, ..., 0.95 (COCO's), and AP75
// at 0.75; each the mean over the object kinds of the area under the precision-recall curve
// (101-point interpolation, COCO's), in percent.
//
// A detection is matched, best score first, to the unmatched truth of its kind that it overlaps
// most, if that overlap reaches the threshold (the measure is a choice: RIoU, ArIoU or the exact
// IoU; each is computed with the truth as the frame, Algorithm 1's G). An object hidden by more
// than kMaxHidden or outside the view is not asked for: a detection that matches one is neither
// right nor wrong, and it counts in no recall.
#pragma once

#include <vector>

#include "mixed/pile.h"
#include "rotated_box/overlap.h"

namespace graspflow::mixed {

struct Detection {
  rotated_box::Box box{};
  ObjectKind kind = ObjectKind::box;
  double score = 0;  ///< in [0, 1]: objectness times the kind's probability
};

/// One image's detections beside its truth.
struct ScoredImage {
  std::vector<Detection> detections;
  std::vector<PileObject> truth;
};

struct ApResult {
  double ap = 0;    ///< percent, mean over thresholds and kinds
  double ap50 = 0;  ///< percent, at 0.50
  double ap75 = 0;  ///< percent, at 0.75
  std::vector<double> per_kind_ap;  ///< percent, mean over thresholds, one per ObjectKind
  int truths = 0;                   ///< objects asked for
  int detections = 0;
};

/// AP of one kind at one threshold, percent; -1 when the kind has no truth to find.
double average_precision(const std::vector<ScoredImage>& images, ObjectKind kind, rotated_box::Measure measure,
                         double threshold, double max_hidden = kMaxHidden);

/// Every figure of Table 1 for one measure. Kinds with no truth in the images are left out of the means.
ApResult evaluate(const std::vector<ScoredImage>& images, rotated_box::Measure measure, double max_hidden = kMaxHidden);

}  // namespace graspflow::mixed
