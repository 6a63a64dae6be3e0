// A pile of rigid objects mixed with towels (source 004): what is true of each object in one
// image, and the data set of such images on disk (graspflow synth --scene mixed writes it;
// graspflow detector train and eval read it; docs/mixed-piles.md).
//
// Layout: three splits, each a folder that capture.rgbd_dir reads as it is:
//   DIR/dataset.yml                 what made it: kind mixed_piles, seed, images per split, size
//   DIR/SPLIT/color/NNNNNN.png      colour, 8-bit BGR          (SPLIT: train, val, test)
//   DIR/SPLIT/depth/NNNNNN.png      the sensor's depth, 16-bit, millimetres, 0 for no reading
//   DIR/SPLIT/labels/NNNNNN.png     8-bit: 0 the table, 1 + i object i, 200 + j towel j
//   DIR/SPLIT/truth/NNNNNN.yml      the objects (below), the towels' count, the table's distance
//   DIR/SPLIT/intrinsics.yml        fx, fy, cx, cy, width, height
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "engine/diagnostics.h"
#include "rotated_box/box.h"

namespace graspflow::mixed {

/// The object shapes of a mixed pile; each is a class of the detector.
enum class ObjectKind { box, can, bottle, cup };
constexpr int kObjectKinds = 4;
const char* to_string(ObjectKind kind);
bool parse_object_kind(const std::string& text, ObjectKind& kind);

struct PileObject {
  ObjectKind kind = ObjectKind::box;
  rotated_box::Box box{};  ///< the smallest rotated rectangle round the whole object in the image, px
  int pixels = 0;          ///< pixels the object would cover alone on the table
  int visible_pixels = 0;  ///< those it covers in the pile (not under a towel or another object)
  double hidden = 0;       ///< 1 - visible / pixels
  bool in_view = false;    ///< its box's centre is in the image
  cv::Vec3d position;      ///< centre of mass, camera frame, m
  cv::Vec4d quaternion;    ///< x, y, z, w: its principal axes into the camera frame
  cv::Vec3d size_m;        ///< its extent along those axes, m
  cv::Vec3b colour;        ///< BGR
  bool towel_coloured = false;  ///< of a towel's colour (source 004: the hard case for colour alone)

  /// Whether a detector is asked to find it: in view and at most `max_hidden` under the towels.
  bool detectable(double max_hidden) const { return in_view && hidden <= max_hidden; }
};

/// How much of an object may be hidden for it to count as one to detect: more hidden than this,
/// a detection of it is neither right nor wrong (docs/mixed-piles.md).
constexpr double kMaxHidden = 0.6;

struct PileTruth {
  std::vector<PileObject> objects;
  int towels = 0;
  double table_distance_m = 0;
};

Status write_truth(const std::string& path, const PileTruth& truth);
/// An error names the file and line.
Result<PileTruth> read_truth(const std::string& path);

/// One image of a split: its files and its truth.
struct PileSample {
  std::string color, depth, labels, truth_file;
  PileTruth truth;
};

/// The splits' names, in order.
const std::vector<std::string>& splits();

/// A sample's colour image (8-bit BGR) and its depth in metres (CV_32F, 0 for no reading); an
/// error names the file that cannot be read or is not a 16-bit depth of the colour's size.
Status read_images(const PileSample& sample, cv::Mat& bgr, cv::Mat& depth_m);

/// Every sample of one split, in name order; an error names the file that is missing or wrong.
Result<std::vector<PileSample>> read_split(const std::string& dir, const std::string& split);

}  // namespace graspflow::mixed
