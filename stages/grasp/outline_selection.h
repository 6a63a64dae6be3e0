// Source 003's grasping point selection (section 4.3.4): the garment turns in view, each view's
// folds are put back into the garment's own frame and voted on, and the rotation stops early
// once one fold has been seen often enough.
//
// "Each fold is then back projected in 3D and if it coincides with previously detected folds, a
// score corresponding to the number of images where it is detected is accumulated. The rotation
// procedure terminates either when a full rotation is completed, or when a fold appears in more
// than 6 images. [...] When no grasping point is selected until the completion of the garment's
// rotation then the fold with the highest score is selected as long as it appears in more than 3
// images."
//
// The garment's frame: the camera's, with the grip's turn about the vertical (the camera's y,
// which points down) through the grip undone, so a fold seen again after a turn lands where it
// was first seen, as far as the cloth hangs the same way.
#pragma once

#include <cstdint>
#include <optional>
#include <unordered_map>
#include <vector>

#include <opencv2/core.hpp>

#include "stages/grasp/outline.h"

namespace graspflow::vision {

/// The grip's turn by `rotation_deg` about the vertical through `grip`, in the sense
/// sim::ClothSim turns it: a point of the garment's frame as the camera sees it then, and back.
class GripTurn {
 public:
  GripTurn(cv::Vec3d grip, double rotation_deg);
  /// A point the camera sees (camera frame) where it lies on the garment: the turn undone.
  cv::Vec3d to_garment(cv::Vec3d p) const;
  /// A point of the garment's frame where the camera sees it: the turn done.
  cv::Vec3d to_camera(cv::Vec3d p) const;

 private:
  cv::Vec3d grip_;
  double c_, s_;  // the turn's cosine and sine, once for all the points it moves
};

/// The views' point clouds merged into one model of the garment, for the collision test ("it is
/// rotated up to 360 degrees while several depth images are acquired and associated point clouds
/// are reconstructed and merged into a single look accurate model used for collision
/// detection"): a layer hidden behind the front one in this view was seen from another. One
/// point per `voxel_m` cube of the garment's frame, the mean of those that fell in it.
class MergedCloud {
 public:
  explicit MergedCloud(double voxel_m = 0.004) : voxel_m_(voxel_m) {}
  /// One view's cloth points (camera frame), taken with the grip at `grip` turned by `rotation_deg`.
  void add_view(const std::vector<cv::Vec3f>& points, cv::Vec3d grip, double rotation_deg);
  /// The model in the camera's frame of a view turned by `rotation_deg`.
  std::vector<cv::Vec3f> in_view(cv::Vec3d grip, double rotation_deg) const;
  size_t size() const { return voxels_.size(); }

 private:
  struct Voxel {
    cv::Vec3d sum;
    int count = 0;
  };
  double voxel_m_;
  std::unordered_map<int64_t, Voxel> voxels_;
};

struct FoldVoteSettings {
  double match_m = 0.03;      ///< a fold within this of a tracked one (garment frame) is that one seen again
  int decide_after = 6;       ///< a fold seen in more views than this ends the rotation (source 003: 6)
  int at_least = 3;           ///< after a full turn, the most-seen fold if seen in more views than this (3)
};

class FoldVotes {
 public:
  struct Fold {
    cv::Vec3d at;            ///< garment frame: the mean of its sightings
    int views = 0;           ///< views it was seen in
    int last_view = -1;
    OutlineCandidate last;   ///< its candidate in the last view it was seen in (camera frame then)
  };

  explicit FoldVotes(FoldVoteSettings settings = {}) : settings_(settings) {}

  /// One view's fold candidates (the others are ignored), `grip` and `rotation_deg` where the
  /// robot held and had turned the garment then. A fold counts once per view.
  void add_view(int view, const std::vector<OutlineCandidate>& candidates, cv::Vec3d grip, double rotation_deg);

  /// The fold seen in more than decide_after views, the most-seen first: the rotation can stop.
  std::optional<Fold> decided() const;
  /// After a full turn: the most-seen fold, if seen in more than at_least views.
  std::optional<Fold> best() const;

  const std::vector<Fold>& folds() const { return folds_; }

 private:
  std::optional<Fold> most_seen(int more_than) const;
  FoldVoteSettings settings_;
  std::vector<Fold> folds_;
};

}  // namespace graspflow::vision
