#include "mixed/average_precision.h"

#include <algorithm>
#include <numeric>

namespace graspflow::mixed {

double average_precision(const std::vector<ScoredImage>& images, ObjectKind kind, rotated_box::Measure measure,
                         double threshold, double max_hidden) {
  struct Ranked {
    double score;
    size_t image, detection;
  };
  std::vector<Ranked> ranked;
  int positives = 0;
  for (size_t i = 0; i < images.size(); ++i) {
    for (size_t d = 0; d < images[i].detections.size(); ++d)
      if (images[i].detections[d].kind == kind) ranked.push_back({images[i].detections[d].score, i, d});
    for (const PileObject& t : images[i].truth)
      if (t.kind == kind && t.detectable(max_hidden)) ++positives;
  }
  if (positives == 0) return -1;
  // Best score first; ties in a fixed order (image, then detection).
  std::stable_sort(ranked.begin(), ranked.end(), [](const Ranked& a, const Ranked& b) { return a.score > b.score; });
  std::vector<std::vector<char>> taken(images.size());
  for (size_t i = 0; i < images.size(); ++i) taken[i].assign(images[i].truth.size(), 0);
  std::vector<char> hit;  // per counted detection: a true positive?
  for (const Ranked& r : ranked) {
    const Detection& d = images[r.image].detections[r.detection];
    const std::vector<PileObject>& truth = images[r.image].truth;
    double best = threshold;
    int match = -1;
    for (size_t t = 0; t < truth.size(); ++t) {
      if (truth[t].kind != kind || (taken[r.image][t] && truth[t].detectable(max_hidden))) continue;
      const double o = rotated_box::overlap(measure, d.box, truth[t].box);
      if (o >= best) best = o, match = static_cast<int>(t);
    }
    if (match < 0) {
      hit.push_back(0);  // a false positive
      continue;
    }
    if (!truth[static_cast<size_t>(match)].detectable(max_hidden)) continue;  // an object not asked for: not counted
    taken[r.image][static_cast<size_t>(match)] = 1;
    hit.push_back(1);
  }
  // Precision made monotone from the right, read at recall 0, 0.01, ..., 1.
  std::vector<double> precision(hit.size()), recall(hit.size());
  int tp = 0;
  for (size_t k = 0; k < hit.size(); ++k) {
    tp += hit[k];
    precision[k] = static_cast<double>(tp) / static_cast<double>(k + 1);
    recall[k] = static_cast<double>(tp) / positives;
  }
  for (size_t k = hit.size(); k-- > 1;) precision[k - 1] = std::max(precision[k - 1], precision[k]);
  double sum = 0;
  size_t k = 0;
  for (int step = 0; step <= 100; ++step) {
    const double r = step / 100.0;
    while (k < recall.size() && recall[k] < r - 1e-12) ++k;
    if (k < recall.size()) sum += precision[k];
  }
  return 100 * sum / 101;
}

ApResult evaluate(const std::vector<ScoredImage>& images, rotated_box::Measure measure, double max_hidden) {
  ApResult out;
  for (const ScoredImage& image : images) {
    out.detections += static_cast<int>(image.detections.size());
    for (const PileObject& t : image.truth) out.truths += t.detectable(max_hidden) ? 1 : 0;
  }
  double ap_sum = 0, ap50_sum = 0, ap75_sum = 0;
  int kinds = 0;
  for (int k = 0; k < kObjectKinds; ++k) {
    const ObjectKind kind = static_cast<ObjectKind>(k);
    double mean = 0;
    bool present = true;
    for (int step = 0; step < 10 && present; ++step) {
      const double threshold = 0.5 + 0.05 * step;
      const double ap = average_precision(images, kind, measure, threshold, max_hidden);
      if (ap < 0) present = false;
      mean += ap / 10;
      if (step == 0) ap50_sum += present ? ap : 0;
      if (step == 5) ap75_sum += ap;
    }
    out.per_kind_ap.push_back(present ? mean : -1);
    if (!present) continue;
    ap_sum += mean;
    ++kinds;
  }
  if (kinds > 0) {
    out.ap = ap_sum / kinds;
    out.ap50 = ap50_sum / kinds;
    out.ap75 = ap75_sum / kinds;
  }
  return out;
}

}  // namespace graspflow::mixed
