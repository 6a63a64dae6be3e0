// TwoWayFlow: what flow.dis and flow.farneback share (source 000, section IV and footnote 6).
//
// Dense flow from the current frame to the previous one and back, computed on the foreground's
// bounding box only (both frames' boxes together, widened by `margin_px`), rescaled so that
// box holds at most `max_megapixels`. The round trip u -> u + F(u) -> u + F(u) + B(u + F(u))
// ends d(u) pixels from u, measured at the resolution the flow was computed at, and gives the
// confidence C(u) = exp(-0.2 d(u)) of footnote 6. The field comes back at full resolution:
// NaN flow and 0 confidence outside the box.
//
// Topology: a window of two frames on `image` (and, optionally, on `foreground`), so the
// stage stays parallel:
//
//   flow: { type: flow.dis, in: { image: { from: capture.left, window: 2 },
//                                 foreground: { from: segment.foreground, window: 2 } } }
//
// The first frame of a stream has no previous one: the output then carries nothing.
#pragma once

#include <opencv2/core.hpp>

#include "engine/stage.h"
#include "stages/debug_images.h"
#include "stages/payload/flow.h"

namespace graspflow::vision {

class TwoWayFlow : public Stage {
 public:
  struct Settings {
    double max_megapixels = 2.0;
    double margin_px = 40;
    static void declare(SettingList<Settings>& s);
  };
  /// The ports and parameters common to every two-way flow stage.
  static void declare(Contract& contract);
  Status open(const Params& params) override;
  Status process(FrameContext& frame) override;
  std::string report() const override { return debug_.report(); }

  /// The flow field from `current` to `previous` (8-bit grey, same size) inside `box`.
  FlowField compute(const cv::Mat& current, const cv::Mat& previous, cv::Rect box) const;

 protected:
  /// Dense flow from `from` to `to`, both 8-bit grey of one size; CV_32FC2.
  virtual cv::Mat flow(const cv::Mat& from, const cv::Mat& to) const = 0;

 private:
  Settings settings_;
  DebugImages debug_;
};

}  // namespace graspflow::vision
