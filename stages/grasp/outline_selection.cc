#include "stages/grasp/outline_selection.h"

#include <cmath>

namespace graspflow::vision {

GripTurn::GripTurn(cv::Vec3d grip, double rotation_deg)
    : grip_(grip), c_(std::cos(rotation_deg * CV_PI / 180)), s_(std::sin(rotation_deg * CV_PI / 180)) {}

cv::Vec3d GripTurn::to_camera(cv::Vec3d p) const {
  // As ClothSim turns an offset o from the grip: (o_x c - o_z s, o_y, o_x s + o_z c).
  const cv::Vec3d o = p - grip_;
  return grip_ + cv::Vec3d(o[0] * c_ - o[2] * s_, o[1], o[0] * s_ + o[2] * c_);
}

cv::Vec3d GripTurn::to_garment(cv::Vec3d p) const {
  const cv::Vec3d o = p - grip_;
  return grip_ + cv::Vec3d(o[0] * c_ + o[2] * s_, o[1], -o[0] * s_ + o[2] * c_);
}

void MergedCloud::add_view(const std::vector<cv::Vec3f>& points, cv::Vec3d grip, double rotation_deg) {
  const GripTurn turn(grip, rotation_deg);
  for (const cv::Vec3f& p : points) {
    const cv::Vec3d g = turn.to_garment(cv::Vec3d(p[0], p[1], p[2]));
    // 21 bits a coordinate: +-4 km at 4 mm, more than any garment needs.
    int64_t key = 0;
    for (int k = 0; k < 3; ++k)
      key = (key << 21) | ((static_cast<int64_t>(std::floor(g[k] / voxel_m_)) + (int64_t{1} << 20)) & 0x1FFFFF);
    Voxel& v = voxels_[key];
    v.sum += g;
    ++v.count;
  }
}

std::vector<cv::Vec3f> MergedCloud::in_view(cv::Vec3d grip, double rotation_deg) const {
  const GripTurn turn(grip, rotation_deg);
  std::vector<cv::Vec3f> out;
  out.reserve(voxels_.size());
  for (const auto& [key, v] : voxels_) {
    const cv::Vec3d p = turn.to_camera(v.sum * (1.0 / v.count));
    out.emplace_back(static_cast<float>(p[0]), static_cast<float>(p[1]), static_cast<float>(p[2]));
  }
  return out;
}

void FoldVotes::add_view(int view, const std::vector<OutlineCandidate>& candidates, cv::Vec3d grip,
                         double rotation_deg) {
  const GripTurn turn(grip, rotation_deg);
  for (const OutlineCandidate& c : candidates) {
    if (!c.fold) continue;
    const cv::Vec3d at = turn.to_garment(c.point);
    Fold* nearest = nullptr;
    double best = settings_.match_m;
    for (Fold& f : folds_) {
      const double d = cv::norm(f.at - at);
      if (d <= best) {
        best = d;
        nearest = &f;
      }
    }
    if (!nearest) {
      folds_.push_back(Fold{at, 1, view, c});
      continue;
    }
    if (nearest->last_view != view) {
      nearest->at = (nearest->at * nearest->views + at) * (1.0 / (nearest->views + 1));
      ++nearest->views;
    }
    // Seen twice in one view (two junctions of one fold): the later sighting is as good.
    nearest->last_view = view;
    nearest->last = c;
  }
}

std::optional<FoldVotes::Fold> FoldVotes::most_seen(int more_than) const {
  const Fold* best = nullptr;
  for (const Fold& f : folds_)
    if (f.views > more_than && (!best || f.views > best->views)) best = &f;
  return best ? std::optional<Fold>(*best) : std::nullopt;
}

std::optional<FoldVotes::Fold> FoldVotes::decided() const { return most_seen(settings_.decide_after); }

std::optional<FoldVotes::Fold> FoldVotes::best() const { return most_seen(settings_.at_least); }

}  // namespace graspflow::vision
