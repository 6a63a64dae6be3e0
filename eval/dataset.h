// Data sets of stereo sequences with ground truth: what `graspflow synth` writes and
// `graspflow eval` reads. docs/evaluation.md describes the layout:
//
//   DIR/dataset.yml                  the sequences, each with its towel and grip
//   DIR/SEQ/left/000000.jpg ...      the images, as capture.stereo_dir reads them
//   DIR/SEQ/right/000000.jpg ...
//   DIR/SEQ/calibration.yml          rectified: image_width, image_height, P1, P2
//   DIR/SEQ/frames.yml               index and rotation_deg of each frame
//   DIR/SEQ/truth.yml                per frame, per towel corner: 3-D, left and right px, labels
//   DIR/SEQ/depth/000000.png         16-bit depth of the left image, millimetres, 0 = background
//   DIR/SEQ/hem/000000.png           16-bit distance along the cloth to the nearest hem, mm;
//                                    65535 where the left image shows no towel
//   DIR/SEQ/flow/000001.flo ...      with --flow-truth: the left image's true flow to the
//                                    previous view (Middlebury .flo), NaN where not seen then
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "engine/diagnostics.h"

namespace graspflow::eval {

struct CornerLabel {
  cv::Point3d position;           ///< left camera frame, metres
  cv::Point2f left, right;        ///< px
  bool visible = false;           ///< against the background: a positive
  bool held = false;              ///< in the gripper
};

struct FrameTruth {
  int index = 0;
  double rotation_deg = 0;
  std::vector<CornerLabel> corners;
};

struct SequenceEntry {
  std::string dir;      ///< relative to the data set
  std::string grip;     ///< point, corner or two_corners
  int towel = 0;        ///< which towel, so that a split keeps a towel's trials together
  int trial = 0;
};

/// The hem map of a view (metres, -1 off the towel) as the 16-bit PNG image synth writes, and back.
cv::Mat hem_to_png(const cv::Mat& hem_m);
cv::Mat hem_from_png(const cv::Mat& png);
constexpr uint16_t kNoTowel = 65535;

Status write_truth(const std::string& path, const std::vector<FrameTruth>& frames);
Status read_truth(const std::string& path, std::vector<FrameTruth>& frames);
Status write_dataset_index(const std::string& path, const std::vector<SequenceEntry>& sequences);
Status read_dataset_index(const std::string& path, std::vector<SequenceEntry>& sequences);

}  // namespace graspflow::eval
