// DebugImages: what a stage produced, written on request into a folder, named by frame.
//
// Every perception stage has the parameter `debug_dir` (empty: off). People would rather look
// than read: the mask, the flow in colour, the score as a heat map, the corners drawn over the
// image; and, for tools that check them, flow as Middlebury .flo and disparity as 16-bit PNG.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>

#include <opencv2/core.hpp>

#include "engine/contract.h"
#include "engine/diagnostics.h"
#include "engine/params.h"
#include "engine/settings.h"

namespace graspflow::vision {

class DebugImages {
 public:
  struct Settings {
    std::string debug_dir;
    static void declare(SettingList<Settings>& s);
  };
  /// Declares `debug_dir` in a stage's contract.
  static void declare(Contract& contract) { contract.settings<Settings>(); }
  /// Reads `debug_dir`; creates the folder when it is set.
  Status open(const Params& params);
  bool enabled() const { return !dir_.empty(); }

  /// DIR/WHAT_SEQ.png (8-bit, or 16-bit for CV_16U).
  void png(const std::string& what, uint64_t seq, const cv::Mat& image) const;
  /// DIR/WHAT_SEQ.flo (Middlebury format).
  void flo(const std::string& what, uint64_t seq, const cv::Mat& flow) const;

  /// "wrote N files to DIR", for the stage's report(); empty when off.
  std::string report() const;

  /// Colour pictures of fields, for png().
  static cv::Mat flow_colour(const cv::Mat& flow, float max_magnitude = 0);
  static cv::Mat heat_map(const cv::Mat& values, float max_value);
  /// A depth image (CV_32F metres, 0 for no reading) as a heat map, nearest hottest, bright
  /// inside `mask` and dimmed outside it.
  static cv::Mat depth_in_mask(const cv::Mat& metres, const cv::Mat& mask);

 private:
  std::string path(const std::string& what, uint64_t seq, const char* extension) const;
  std::string dir_;
  mutable std::atomic<uint64_t> written_{0};  // parallel stages write from several workers
};

}  // namespace graspflow::vision
